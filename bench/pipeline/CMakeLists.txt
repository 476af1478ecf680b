# bench/pipeline (issue 9, "Load and speed"): recorded windows through the three services on loopback,
# and the transport's ceiling with ddsperf in the same run (run.sh). Not a ctest; docs/performance.md.
# phm-fit-compare: the feature service's Newton refinement against the previous Brent refinement on the
# same recorded windows (largest feature differences, CPU per window).
if(TARGET phm_plant_sim)
  add_executable(phm-pipeline-bench pipeline_bench.cpp)
  target_link_libraries(phm-pipeline-bench PRIVATE phm_common phm_plant_sim)
  add_dependencies(phm-pipeline-bench phm-feature phm-anomaly phm-prognostics)
  add_executable(phm-fit-compare fit_compare.cpp)
  target_link_libraries(phm-fit-compare PRIVATE phm_feature_core phm_plant_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
  configure_file(run.sh ${CMAKE_CURRENT_BINARY_DIR}/run.sh @ONLY)
endif()
