# phm_prognostics_core: pure prognostics of paper §6 (Eq. 20–25): Eq. 24 model tuned over a moving window,
# SIR particle filter, long-term prediction to the failure threshold, exact state persistence.
# phm_prognostics_metrics: §6.2 metrics (Eq. 26–27, α-λ, prognostic horizon, interval coverage).
# No DDS, no database.
add_library(phm_prognostics_core STATIC
  src/actuator_track.cpp
  src/degradation_model.cpp
  src/exposure_prognoser.cpp
  src/particle_filter.cpp
  src/predictor.cpp
  src/prognoser.cpp
  src/prognoser_config.cpp
  src/prognoser_history.cpp
  src/prognostics_config.cpp
  src/uncertainty.cpp
  src/variate_stream.cpp)
add_library(phm::prognostics_core ALIAS phm_prognostics_core)
target_include_directories(phm_prognostics_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(phm_prognostics_core PUBLIC cxx_std_20)
# Eigen types appear in the public headers.
# The thermal exposure (plant_sim/exposure.hpp, shared with the simulator) and the mission climatology
# (the sequencer's MissionPlanner) of the exposure model.
target_link_libraries(phm_prognostics_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json phm::util phm_plant_thermal phm_sequencer_core
                                           phm_parameters PRIVATE phm_feature_core Threads::Threads)

add_library(phm_prognostics_metrics STATIC src/metrics.cpp)
add_library(phm::prognostics_metrics ALIAS phm_prognostics_metrics)
target_include_directories(phm_prognostics_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(phm_prognostics_metrics PUBLIC cxx_std_20)
