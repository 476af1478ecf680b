# Tests of services/feature/core (label: feature).
include(GoogleTest)
add_executable(feature_core_test features_test.cpp window_validation_test.cpp test_id_tracker_test.cpp)
target_link_libraries(feature_core_test PRIVATE phm_feature_core GTest::gtest_main)
gtest_discover_tests(feature_core_test PROPERTIES LABELS feature)
