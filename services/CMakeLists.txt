# PHM_SKIP_AREAS (developers only): areas to leave out of a build while they are being written.
# One folder per service: a pure core library (services/<name>/core) and a thin main.cpp.
foreach(_svc ema_sim sequencer feature anomaly prognostics watch dashboard)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_svc}/CMakeLists.txt AND NOT _svc IN_LIST PHM_SKIP_AREAS)
    add_subdirectory(${_svc})
  endif()
endforeach()
