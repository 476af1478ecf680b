# Integration tests of phm-anomaly (real processes, loopback DDS; label: integration). The harness is in
# tests/integration/ (phm_it_harness); each executable has its own DDS domain.
add_executable(it_anomaly_restart anomaly_restart_test.cpp)
target_link_libraries(it_anomaly_restart PRIVATE phm_it_harness GTest::gtest_main)
add_dependencies(it_anomaly_restart phm-anomaly)
add_test(NAME it_anomaly_restart COMMAND it_anomaly_restart)
set_tests_properties(it_anomaly_restart PROPERTIES LABELS integration TIMEOUT 90
                     ENVIRONMENT "PHM_TEST_DOMAIN=122")
