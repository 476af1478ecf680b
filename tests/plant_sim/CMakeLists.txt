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

# The plant's results do not depend on the optimisation level: its sources compiled at -O0 (as in a
# Debug build) against this build's library, on both plant paths (plant_opt_level_identity.sh).
find_package(SUNDIALS 6 REQUIRED)  # imported targets are directory-scoped
get_target_property(_plant_sources phm_plant_sim SOURCES)
list(TRANSFORM _plant_sources PREPEND ${PROJECT_SOURCE_DIR}/plant_sim/)
add_executable(plant_path_dump plant_path_dump.cpp)
target_link_libraries(plant_path_dump PRIVATE phm_plant_sim)
add_executable(plant_path_dump_O0 plant_path_dump.cpp ${_plant_sources})
target_compile_options(plant_path_dump_O0 PRIVATE -O0)
target_include_directories(plant_path_dump_O0 PRIVATE ${PROJECT_SOURCE_DIR}/plant_sim/include ${PROJECT_SOURCE_DIR}/plant_sim/src)
target_compile_features(plant_path_dump_O0 PRIVATE cxx_std_20)
target_link_libraries(plant_path_dump_O0 PRIVATE phm_plant_thermal Eigen3::Eigen nlohmann_json::nlohmann_json
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)
add_test(NAME plant_opt_level_identity
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plant_opt_level_identity.sh $<TARGET_FILE:plant_path_dump>
                 $<TARGET_FILE:plant_path_dump_O0>)
set_tests_properties(plant_opt_level_identity PROPERTIES LABELS plant_sim TIMEOUT 300)
