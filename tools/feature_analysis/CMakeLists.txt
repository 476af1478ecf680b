# phm-feature-analysis (issue 5, "Offline analysis for people"): feature selection over W_f on the plant
# model (§4.1), the Eq. 19 map fit and the detectors' error rates on plant series (§5). Needs the
# plant model; not built when plant_sim is skipped.
if(TARGET phm_plant_sim)
  add_library(phm_feature_analysis STATIC feature_analysis.cpp)
  target_include_directories(phm_feature_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(phm_feature_analysis PUBLIC phm_plant_sim phm_feature_core phm_anomaly_core
                        PRIVATE Eigen3::Eigen Threads::Threads)

  add_executable(phm-feature-analysis main.cpp)
  target_link_libraries(phm-feature-analysis PRIVATE phm_feature_analysis CLI11::CLI11 nlohmann_json::nlohmann_json)
  install(TARGETS phm-feature-analysis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

  # The metrics and the selection rule on hand-made points (label: feature).
  add_executable(feature_analysis_test feature_analysis_test.cpp)
  target_link_libraries(feature_analysis_test PRIVATE phm_feature_analysis GTest::gtest_main)
  add_test(NAME feature_analysis_test COMMAND feature_analysis_test)
  set_tests_properties(feature_analysis_test PROPERTIES LABELS feature TIMEOUT 60)
endif()
