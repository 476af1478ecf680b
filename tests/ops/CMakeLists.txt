# tests/ops: the operations deliverables of issue 8 (deploy/, cmake/Packaging.cmake,
# docs/operations.md). Label `ops`:  ctest --test-dir build -L ops
#
#  ops_install_layout   cmake --install into a staging prefix; the layout and every path the
#                       units and default configuration name                     (fixture ops_stage)
#  ops_units_verify     systemd-analyze verify of every unit: exit 0 and nothing on stderr
#  ops_units_security   systemd-analyze security --offline=yes: every unit 2.0 or better
#  ops_deb_package      cpack -G DEB, dpkg-deb -x into a root, the layout, control, conffiles
#  ops_security_tool    phm-security: layout, modes, signatures, usage errors
#  ops_sd_notify        phm-feature under a fake NOTIFY_SOCKET: READY=1, WATCHDOG=1, STOPPING=1
#  ops_security_permissions  per-role least privilege at entity creation; refused credentials
#  ops_dds_security     unsecured / foreign participants receive and inject nothing
#  ops_demo_secure      ./phm demo --secure (tools/demo.sh) runs the whole fleet secured
# DDS tests have their own domains (150-154), apart from tests/integration's.

set(_ops_stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
set(_ops_scripts ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME ops_install_layout
         COMMAND bash ${_ops_scripts}/install_layout_test.sh ${PROJECT_BINARY_DIR} ${_ops_stage} 154)
set_tests_properties(ops_install_layout PROPERTIES LABELS ops TIMEOUT 60 FIXTURES_SETUP ops_stage
                     RESOURCE_LOCK ops_install)

add_test(NAME ops_units_verify COMMAND bash ${_ops_scripts}/units_verify_test.sh ${_ops_stage})
set_tests_properties(ops_units_verify PROPERTIES LABELS ops TIMEOUT 60 FIXTURES_REQUIRED ops_stage)

add_test(NAME ops_units_security COMMAND bash ${_ops_scripts}/units_security_test.sh ${_ops_stage} 2.0)
set_tests_properties(ops_units_security PROPERTIES LABELS ops TIMEOUT 60 FIXTURES_REQUIRED ops_stage)

add_test(NAME ops_deb_package
         COMMAND bash ${_ops_scripts}/deb_package_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb
                 ${PROJECT_VERSION})
set_tests_properties(ops_deb_package PROPERTIES LABELS ops TIMEOUT 240 RESOURCE_LOCK ops_install)  # 82 s alone; over 120 s when the suite loads both cores

add_test(NAME ops_security_tool
         COMMAND bash ${_ops_scripts}/security_tool_test.sh ${PROJECT_SOURCE_DIR}/deploy/security/phm-security
                 ${CMAKE_CURRENT_BINARY_DIR}/security-tool)
set_tests_properties(ops_security_tool PROPERTIES LABELS ops TIMEOUT 60)

# Multi-process tests on the integration harness.
function(phm_add_ops_test name domain)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE phm_it_harness GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
  target_compile_definitions(${name} PRIVATE
    PHM_SECURITY_TOOL="${PROJECT_SOURCE_DIR}/deploy/security/phm-security")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS ops TIMEOUT 90 ENVIRONMENT "PHM_TEST_DOMAIN=${domain}")
endfunction()

phm_add_ops_test(ops_sd_notify 150 sd_notify_test.cpp)
phm_add_ops_test(ops_security_permissions 151 security_permissions_test.cpp)
phm_add_ops_test(ops_dds_security 152 dds_security_test.cpp)

phm_add_ops_test(ops_demo_secure 153 demo_secure_test.cpp)
target_compile_definitions(ops_demo_secure PRIVATE PHM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PHM_DEMO_HOURS="3")
target_include_directories(ops_demo_secure PRIVATE ${PROJECT_SOURCE_DIR}/tests/dashboard)  # http_client.hpp
add_dependencies(ops_demo_secure phm-dashboard)
set_tests_properties(ops_demo_secure PROPERTIES TIMEOUT 150)
