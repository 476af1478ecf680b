# Tools for operators and tests.
add_executable(phm-probe probe/main.cpp)
target_link_libraries(phm-probe PRIVATE phm_common)
install(TARGETS phm-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_subdirectory(feature_analysis)
add_subdirectory(inject)
if(TARGET phm_plant_sim)
  add_subdirectory(plant_sweep)
endif()
# tools/eval/ is being added by another change; until it is committed a clone must still configure.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/eval/CMakeLists.txt)
  add_subdirectory(eval)
endif()
