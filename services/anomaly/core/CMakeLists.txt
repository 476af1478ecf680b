# phm_anomaly_core: pure anomaly detectors of paper §5 (no DDS, no database).
add_library(phm_anomaly_core STATIC
  src/detection_track.cpp
  src/detector_config.cpp
  src/exceedance_test.cpp
  src/data_driven_detector.cpp
  src/particle_filter_detector.cpp
  src/cubic_map.cpp
  src/detector_factory.cpp)
add_library(phm::anomaly_core ALIAS phm_anomaly_core)
target_include_directories(phm_anomaly_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(phm_anomaly_core PUBLIC cxx_std_20)
target_link_libraries(phm_anomaly_core PUBLIC phm_util phm_parameters nlohmann_json::nlohmann_json PRIVATE phm_feature_core Eigen3::Eigen)
