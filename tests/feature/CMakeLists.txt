# Tests of services/feature/core (label: feature).
include(GoogleTest)
add_executable(feature_core_test features_test.cpp refinement_test.cpp window_validation_test.cpp test_id_tracker_test.cpp)
target_link_libraries(feature_core_test PRIVATE phm_feature_core GTest::gtest_main)
gtest_discover_tests(feature_core_test PROPERTIES LABELS feature)

add_executable(feature_table_test feature_table_test.cpp)
target_link_libraries(feature_table_test PRIVATE phm_feature_sample phm_common phm_prognostics_core GTest::gtest_main)
gtest_discover_tests(feature_table_test PROPERTIES LABELS feature)

# libFuzzer over validation + features, built with clang at test time (the project compiler may be gcc).
find_program(PHM_CLANGXX NAMES clang++ clang++-14 PATHS /usr/bin)
if(PHM_CLANGXX)
  get_property(_fuzz_sources GLOBAL PROPERTY PHM_FEATURE_CORE_SOURCES)
  get_property(_fuzz_include GLOBAL PROPERTY PHM_FEATURE_CORE_INCLUDE_DIR)
  get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(_json_inc nlohmann_json::nlohmann_json INTERFACE_INCLUDE_DIRECTORIES)
  set(_fuzz_out ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  set(_fuzz_script ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.cmake)
  add_test(NAME feature_fuzz_build
           COMMAND ${CMAKE_COMMAND} -DMODE=build -DCLANG=${PHM_CLANGXX} -DOUT_DIR=${_fuzz_out}
                   "-DSOURCES=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/window_fuzz.cpp;${_fuzz_sources}"
                   "-DINCLUDES=${_fuzz_include};${_eigen_inc};${_json_inc}"
                   "-DHEADER_DIRS=${_fuzz_include}" -P ${_fuzz_script})
  add_test(NAME feature_fuzz_run
           COMMAND ${CMAKE_COMMAND} -DMODE=run -DOUT_DIR=${_fuzz_out} -DSECONDS=10 -P ${_fuzz_script})
  add_test(NAME feature_fuzz_canary
           COMMAND ${CMAKE_COMMAND} -DMODE=canary -DOUT_DIR=${_fuzz_out} -P ${_fuzz_script})
  set_tests_properties(feature_fuzz_build PROPERTIES LABELS feature FIXTURES_SETUP feature_fuzz TIMEOUT 300)
  set_tests_properties(feature_fuzz_run feature_fuzz_canary PROPERTIES LABELS feature
                       FIXTURES_REQUIRED feature_fuzz TIMEOUT 120)
else()
  add_test(NAME feature_fuzz_run COMMAND sh -c "echo 'clang++ not found: libFuzzer test skipped'; exit 77")
  set_tests_properties(feature_fuzz_run PROPERTIES LABELS feature SKIP_RETURN_CODE 77)
endif()

# The features on plant-model windows (needs the plant_sim library of the same tree).
if(TARGET phm_plant_sim)
  add_executable(feature_plant_test plant_windows_test.cpp)
  target_link_libraries(feature_plant_test PRIVATE phm_feature_core phm_plant_sim GTest::gtest_main)
  gtest_discover_tests(feature_plant_test PROPERTIES LABELS feature)
endif()

# The in-place reading of received windows (window_cdr.hpp) against Cyclone's own serialisation, in
# one process on its own DDS domains (230 and 231, one per encoding).
add_executable(feature_cdr_test window_cdr_test.cpp)
target_link_libraries(feature_cdr_test PRIVATE phm_feature_core phm_common GTest::gtest_main)
target_compile_definitions(feature_cdr_test PRIVATE PHM_DDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/dds/cyclone-loopback.xml")
gtest_discover_tests(feature_cdr_test PROPERTIES LABELS feature)

# The service's worker pool (services/feature/worker_pool.hpp, header only).
add_executable(feature_worker_pool_test worker_pool_test.cpp)
target_include_directories(feature_worker_pool_test PRIVATE ${PROJECT_SOURCE_DIR}/services/feature)
target_link_libraries(feature_worker_pool_test PRIVATE GTest::gtest_main Threads::Threads)
gtest_discover_tests(feature_worker_pool_test PROPERTIES LABELS feature)

# The features do not depend on the instruction set: the core's sources built for the x86-64 baseline
# alone against the library that dispatches to AVX2 (feature_isa_identity.sh).
if(TARGET phm_plant_sim)
  get_property(_isa_sources GLOBAL PROPERTY PHM_FEATURE_CORE_SOURCES)
  get_property(_isa_include GLOBAL PROPERTY PHM_FEATURE_CORE_INCLUDE_DIR)
  add_executable(feature_isa_dump feature_isa_dump.cpp)
  target_link_libraries(feature_isa_dump PRIVATE phm_feature_core phm_plant_sim)
  add_executable(feature_isa_dump_baseline feature_isa_dump.cpp ${_isa_sources})
  target_compile_definitions(feature_isa_dump_baseline PRIVATE PHM_FEATURE_BASELINE_ONLY)
  target_include_directories(feature_isa_dump_baseline PRIVATE ${_isa_include})
  target_compile_features(feature_isa_dump_baseline PRIVATE cxx_std_20)
  target_link_libraries(feature_isa_dump_baseline PRIVATE phm_plant_sim nlohmann_json::nlohmann_json Eigen3::Eigen)
  add_test(NAME feature_isa_identity
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/feature_isa_identity.sh $<TARGET_FILE:feature_isa_dump>
                   $<TARGET_FILE:feature_isa_dump_baseline>)
  set_tests_properties(feature_isa_identity PROPERTIES LABELS feature SKIP_RETURN_CODE 77 TIMEOUT 120)

  # Nor on the optimisation level: the core's sources (with their AVX2 clones) compiled at -O0, as in a
  # Debug build, against the library of this build (-O2 in Release). Only the five core sources and the
  # dump are compiled again, without optimisation (cheap).
  add_executable(feature_isa_dump_O0 feature_isa_dump.cpp ${_isa_sources})
  target_compile_options(feature_isa_dump_O0 PRIVATE -O0)
  target_include_directories(feature_isa_dump_O0 PRIVATE ${_isa_include})
  target_compile_features(feature_isa_dump_O0 PRIVATE cxx_std_20)
  target_link_libraries(feature_isa_dump_O0 PRIVATE phm_plant_sim nlohmann_json::nlohmann_json Eigen3::Eigen)
  add_test(NAME feature_opt_level_identity
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/feature_opt_level_identity.sh $<TARGET_FILE:feature_isa_dump>
                   $<TARGET_FILE:feature_isa_dump_O0>)
  set_tests_properties(feature_opt_level_identity PROPERTIES LABELS feature TIMEOUT 120)
endif()
