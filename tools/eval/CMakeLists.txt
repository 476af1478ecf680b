# phm-eval (issue 7): the paper's evaluation on 20 seeded lives, in-process through the services' cores (the
# configurations and per-actuator rules the services run; phm_eval) and, with --bus, through the live processes. Needs the plant model.
if(TARGET phm_plant_sim AND TARGET phm_feature_analysis)
  add_library(phm_eval STATIC eval_pipeline.cpp eval_summary.cpp eval_report.cpp eval_bus.cpp)
  target_include_directories(phm_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(phm_eval PUBLIC phm_plant_sim phm_ema_sim_core phm_sequencer_core phm_feature_core
                        phm_anomaly_core phm_prognostics_core phm_prognostics_metrics phm_common Threads::Threads)

  add_executable(phm-eval main.cpp)
  target_link_libraries(phm-eval PRIVATE phm_eval phm_feature_analysis CLI11::CLI11)
  # Defaults of the build tree (overridable on the command line; nothing of this machine is in the repo).
  target_compile_definitions(phm-eval PRIVATE
    PHM_DEFAULT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/config"
    PHM_DEFAULT_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
    PHM_DEFAULT_DDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/dds/cyclone-loopback.xml")
  install(TARGETS phm-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
