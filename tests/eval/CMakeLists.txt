# Tests of tools/eval (phm_eval, phm-eval): the summary computations on hand-computed cases, the data-set
# loaders, and one end-to-end run on two short lives (plus, label integration, the --bus comparison).
if(TARGET phm-eval)
  add_executable(eval_unit_test eval_summary_test.cpp eval_datasets_test.cpp)
  target_link_libraries(eval_unit_test PRIVATE phm_eval GTest::gtest_main)
  target_compile_definitions(eval_unit_test PRIVATE PHM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  include(GoogleTest)
  gtest_discover_tests(eval_unit_test PROPERTIES LABELS eval DISCOVERY_TIMEOUT 30)

  # Two short lives (end of life in about 30 flight hours), small detector and prognoser windows so that
  # detection, prognosis and scoring all happen in seconds; --jobs 1 and --jobs 2 must agree.
  add_executable(eval_end_to_end_test eval_end_to_end_test.cpp)
  target_link_libraries(eval_end_to_end_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(eval_end_to_end_test PRIVATE PHM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PHM_EVAL_EXE="$<TARGET_FILE:phm-eval>" PHM_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_test(NAME eval_end_to_end_test COMMAND eval_end_to_end_test --gtest_filter=-*Bus*)
  set_tests_properties(eval_end_to_end_test PROPERTIES LABELS eval TIMEOUT 180)
  # phm-eval --bus on the same two lives, to their end of life (domain 60). Needs the service executables.
  add_test(NAME it_eval_bus COMMAND eval_end_to_end_test --gtest_filter=EvalBus.TheLiveProcesses*)
  set_tests_properties(it_eval_bus PROPERTIES LABELS "eval;integration" TIMEOUT 240 ENVIRONMENT "PHM_TEST_DOMAIN=60")
  # The same on the fast plant path (--plant fast; domains 190-191).
  add_test(NAME it_eval_bus_fast COMMAND eval_end_to_end_test --gtest_filter=EvalBus.TheFastPlant*)
  set_tests_properties(it_eval_bus_fast PROPERTIES LABELS "eval;integration" TIMEOUT 240 ENVIRONMENT "PHM_TEST_DOMAIN=190")
endif()
