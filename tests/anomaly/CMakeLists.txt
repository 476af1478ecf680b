# Tests of services/anomaly/core (label: anomaly).
include(GoogleTest)
add_executable(anomaly_core_test exceedance_test_test.cpp cubic_map_test.cpp detector_config_test.cpp
               data_driven_detector_test.cpp particle_filter_detector_test.cpp)
target_link_libraries(anomaly_core_test PRIVATE phm_anomaly_core GTest::gtest_main nlohmann_json::nlohmann_json)
gtest_discover_tests(anomaly_core_test PROPERTIES LABELS anomaly)

# Not a test: prints the error-rate table of docs/services/anomaly.md.
add_executable(anomaly_error_rates anomaly_error_rates.cpp)
target_link_libraries(anomaly_error_rates PRIVATE phm_anomaly_core)
