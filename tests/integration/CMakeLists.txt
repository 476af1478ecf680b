# Multi-process integration tests: real executables, real Cyclone DDS on loopback. Each test
# executable gets its own DDS domain (PHM_TEST_DOMAIN) so that ctest can run them in parallel.
add_library(phm_it_harness STATIC harness.cpp)
target_link_libraries(phm_it_harness PUBLIC phm_common GTest::gtest)
target_compile_definitions(phm_it_harness PRIVATE
  PHM_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
  PHM_DDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/dds/cyclone-loopback.xml")

# phm_add_integration_test(NAME source... [TIMEOUT s] [DEPENDS exe...])
set_property(GLOBAL PROPERTY PHM_NEXT_TEST_DOMAIN 10)
function(phm_add_integration_test name)
  cmake_parse_arguments(IT "" "TIMEOUT" "SOURCES" ${ARGN})
  get_property(_domain GLOBAL PROPERTY PHM_NEXT_TEST_DOMAIN)
  math(EXPR _next "${_domain} + 1")
  set_property(GLOBAL PROPERTY PHM_NEXT_TEST_DOMAIN ${_next})
  add_executable(${name} ${IT_SOURCES})
  target_link_libraries(${name} PRIVATE phm_it_harness GTest::gtest_main)
  if(NOT IT_TIMEOUT)
    set(IT_TIMEOUT 120)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT ${IT_TIMEOUT}
                       ENVIRONMENT "PHM_TEST_DOMAIN=${_domain}")
endfunction()

phm_add_integration_test(it_bus_roundtrip SOURCES bus_roundtrip_test.cpp)
phm_add_integration_test(it_services_lifecycle SOURCES services_lifecycle_test.cpp)
target_compile_definitions(it_services_lifecycle PRIVATE PHM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
phm_add_integration_test(it_ema_sim_bus SOURCES ema_sim_bus_test.cpp TIMEOUT 300)
target_link_libraries(it_ema_sim_bus PRIVATE phm_plant_sim)
phm_add_integration_test(it_prognostics_bus SOURCES prognostics_bus_test.cpp TIMEOUT 240)
phm_add_integration_test(it_chain_faults SOURCES chain_faults_test.cpp TIMEOUT 240)
phm_add_integration_test(it_sequencer_retry SOURCES sequencer_retry_test.cpp TIMEOUT 240)
