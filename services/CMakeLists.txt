# One folder per service: a pure core library (services/<name>/core) and a thin main.cpp.
foreach(_svc ema_sim sequencer feature anomaly prognostics watch)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_svc}/CMakeLists.txt)
    add_subdirectory(${_svc})
  endif()
endforeach()
