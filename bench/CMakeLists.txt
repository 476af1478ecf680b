# One folder per benchmark area: bench/<area>/ measures <area>/ (see docs/performance.md).
file(GLOB _phm_test_areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_area IN LISTS _phm_test_areas)
  if(IS_DIRECTORY ${_area} AND EXISTS ${_area}/CMakeLists.txt)
    add_subdirectory(${_area})
  endif()
endforeach()
