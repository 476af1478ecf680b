# tests/config: the executables' declared parameters (common/include/phm/common/parameters.hpp), seen from
# outside: every executable reads --config and refuses what it does not know (exit 78, the nearest key
# named), and the docs' key tables are the declarations (tools/docs/config_keys.py). No DDS.
set(_phm_config_exes phm-feature phm-anomaly phm-prognostics phm-sequencer phm-ema-sim phm-watch phm-dashboard)

add_test(NAME config_refuses_unknown
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/config_refuses_unknown_test.sh ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/work ${_phm_config_exes})
set_tests_properties(config_refuses_unknown PROPERTIES LABELS config TIMEOUT 60)

add_test(NAME config_keys_docs COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/docs/config_keys.py ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(config_keys_docs PROPERTIES LABELS config TIMEOUT 60)
