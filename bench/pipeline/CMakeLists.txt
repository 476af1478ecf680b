# bench/pipeline (issue 9, "Load and speed"): recorded windows through the three services on loopback,
# and the transport's ceiling with ddsperf in the same run (run.sh). Not a ctest; docs/performance.md.
if(TARGET phm_plant_sim)
  add_executable(phm-pipeline-bench pipeline_bench.cpp)
  target_link_libraries(phm-pipeline-bench PRIVATE phm_common phm_plant_sim)
  add_dependencies(phm-pipeline-bench phm-feature phm-anomaly phm-prognostics)
  configure_file(run.sh ${CMAKE_CURRENT_BINARY_DIR}/run.sh @ONLY)
endif()
