# Tests of services/prognostics/core (phm_prognostics_core, phm_prognostics_metrics).
add_executable(test_prognostics
  degradation_model_test.cpp
  particle_filter_test.cpp
  predictor_test.cpp
  prognoser_test.cpp
  history_threads_test.cpp
  actuator_track_test.cpp
  prognoser_config_test.cpp
  metrics_test.cpp
  exposure_prognoser_test.cpp
  exposure_track_test.cpp)
target_include_directories(test_prognostics PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/services/prognostics/core/src)  # internal helpers (f64_base64.hpp) tested directly
target_link_libraries(test_prognostics PRIVATE phm_prognostics_core phm_prognostics_metrics GTest::gtest_main Threads::Threads)
include(GoogleTest)
gtest_discover_tests(test_prognostics PROPERTIES LABELS prognostics DISCOVERY_TIMEOUT 30)
