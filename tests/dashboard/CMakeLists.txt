# Tests of services/dashboard (label: dashboard). The core alone, then phm-dashboard as a real process
# on loopback DDS with HTTP on 127.0.0.1 (the integration harness of tests/integration/), and a real
# browser on its pages. DDS domains 160-169 are this folder's.
include(GoogleTest)
add_executable(dashboard_core_test fleet_model_test.cpp)
target_link_libraries(dashboard_core_test PRIVATE phm_dashboard_core GTest::gtest_main)
gtest_discover_tests(dashboard_core_test PROPERTIES LABELS dashboard)

# phm-dashboard on the bus: the API, live updates, metrics (promtool), bad requests (domain 160).
find_program(PHM_PROMTOOL promtool)  # Debian package prometheus
if(NOT PHM_PROMTOOL)
  set(PHM_PROMTOOL "")
endif()
function(phm_add_dashboard_test name domain timeout)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE phm_it_harness GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
  add_dependencies(${name} phm-dashboard)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "dashboard;integration" TIMEOUT ${timeout}
                       ENVIRONMENT "PHM_TEST_DOMAIN=${domain}")
endfunction()
phm_add_dashboard_test(it_dashboard_bus 160 120 dashboard_bus_test.cpp)
find_program(PHM_PROMETHEUS prometheus)
if(NOT PHM_PROMETHEUS)
  set(PHM_PROMETHEUS "")
endif()
target_compile_definitions(it_dashboard_bus PRIVATE PHM_PROMTOOL="${PHM_PROMTOOL}" PHM_PROMETHEUS="${PHM_PROMETHEUS}")

# A real browser on the pages (domain 161): headless chromium through chromedriver (python3-selenium).
phm_add_dashboard_test(it_dashboard_browser 161 120 dashboard_browser_test.cpp)
target_compile_definitions(it_dashboard_browser PRIVATE
  PHM_BROWSER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py"
  PHM_ARTIFACT_DIR="${CMAKE_CURRENT_BINARY_DIR}/artifacts")
set_tests_properties(it_dashboard_browser PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# ./phm demo --surfaces 3 --hold: the URL, the fleet, the page after the run (domain 162).
phm_add_dashboard_test(it_dashboard_demo 162 200 dashboard_demo_test.cpp)
target_compile_definitions(it_dashboard_demo PRIVATE PHM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(it_dashboard_demo phm-ema-sim phm-sequencer phm-feature phm-anomaly phm-prognostics phm-watch)
