# Integration tests of phm-feature (real process, loopback DDS; label: integration). The harness is in
# tests/integration/ (phm_it_harness); each executable has its own DDS domain.
add_executable(it_feature_malformed feature_malformed_windows_test.cpp)
target_link_libraries(it_feature_malformed PRIVATE phm_it_harness GTest::gtest_main)
add_dependencies(it_feature_malformed phm-feature)
add_test(NAME it_feature_malformed COMMAND it_feature_malformed)
set_tests_properties(it_feature_malformed PROPERTIES LABELS integration TIMEOUT 60
                     ENVIRONMENT "PHM_TEST_DOMAIN=121")
