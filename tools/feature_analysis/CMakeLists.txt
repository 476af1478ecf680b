# phm-feature-analysis (issue 5, "Offline analysis for people"): feature selection over W_f on the plant
# model (§4.1), the Eq. 19 map fit and the detectors' error rates on plant series (§5). Needs the
# plant model; not built when plant_sim is skipped.
if(TARGET phm_plant_sim)
  add_executable(phm-feature-analysis main.cpp feature_analysis.cpp)
  target_link_libraries(phm-feature-analysis PRIVATE phm_plant_sim phm_feature_core phm_anomaly_core
                        Eigen3::Eigen CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
  install(TARGETS phm-feature-analysis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
