# Tests of services/dashboard (label: dashboard). The core alone, then phm-dashboard as a real process
# on loopback DDS with HTTP on 127.0.0.1 (the integration harness of tests/integration/), and a real
# browser on its pages. DDS domains 160-169 are this folder's.
include(GoogleTest)
add_executable(dashboard_core_test fleet_model_test.cpp)
target_link_libraries(dashboard_core_test PRIVATE phm_dashboard_core GTest::gtest_main)
gtest_discover_tests(dashboard_core_test PROPERTIES LABELS dashboard)
