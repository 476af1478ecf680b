# Reliability tests of issue 9 (real services, real Cyclone DDS; label: reliability). The harness is in
# tests/integration/ (phm_it_harness). DDS domains 70-79 are this folder's.
#   it_bad_input  phm-inject against phm-feature, phm-anomaly and phm-prognostics on loopback
#   it_two_hosts  simulators and services in two network namespaces, link down mid-run (root only)
#   it_held_back  a consumer stopped mid-stream: phm-feature's writer does not wait for it
function(phm_add_reliability_test name domain timeout)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE phm_it_harness GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "integration;reliability" TIMEOUT ${timeout}
                       ENVIRONMENT "PHM_TEST_DOMAIN=${domain}")
endfunction()

phm_add_reliability_test(it_bad_input 70 180 bad_input_test.cpp)
add_dependencies(it_bad_input phm-feature phm-anomaly phm-prognostics phm-inject)
# Its flood of all three topics takes both cores for about 20 s by design: alone, not beside tests whose
# liveness timeouts (the simulators' 3 s partner timeout) it could trip.
set_tests_properties(it_bad_input PROPERTIES PROCESSORS 2)
phm_add_reliability_test(it_two_hosts 71 180 two_hosts_test.cpp)
add_dependencies(it_two_hosts phm-feature phm-anomaly phm-prognostics phm-ema-sim phm-sequencer phm-probe)
phm_add_reliability_test(it_held_back 72 180 held_back_test.cpp)
add_dependencies(it_held_back phm-feature phm-anomaly)
