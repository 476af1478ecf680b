# One folder per benchmark area: bench/<area>/ measures <area>/ (see docs/performance.md).
file(GLOB _phm_test_areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_area IN LISTS _phm_test_areas)
  get_filename_component(_name ${_area} NAME)
  if(IS_DIRECTORY ${_area} AND EXISTS ${_area}/CMakeLists.txt AND NOT _name IN_LIST PHM_SKIP_AREAS)
    add_subdirectory(${_area})
  endif()
endforeach()
