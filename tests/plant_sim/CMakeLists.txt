# Tests of plant_sim/ (issue 3): analytic validation of the EMA model and of the pair runners.
add_executable(phm_plant_sim_tests
  params_test.cpp
  actuator_model_test.cpp
  thermal_test.cpp
  test_plan_test.cpp
  pair_test_test.cpp
  exponential_partition_test.cpp
  normal_variate_test.cpp
  exponential_rk_test.cpp
  exposure_test.cpp)
target_link_libraries(phm_plant_sim_tests PRIVATE phm_plant_sim GTest::gtest_main)
# exponential_partition_test.cpp tests an internal class of the library.
target_include_directories(phm_plant_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/plant_sim/src)
target_compile_definitions(phm_plant_sim_tests PRIVATE
  PHM_PLANT_PARAMS_FILE="${PROJECT_SOURCE_DIR}/plant_sim/params/aileron_ema.json")
include(GoogleTest)
gtest_discover_tests(phm_plant_sim_tests PROPERTIES LABELS plant_sim DISCOVERY_TIMEOUT 60)

# The fast path against the reference, features included (needs the feature core of the same tree).
add_executable(phm_plant_fast_path_test fast_path_test.cpp)
target_link_libraries(phm_plant_fast_path_test PRIVATE phm_plant_sim phm_feature_core GTest::gtest_main)
gtest_discover_tests(phm_plant_fast_path_test PROPERTIES LABELS plant_sim DISCOVERY_TIMEOUT 60)
