# phm-inject (issue 9, "Bad input"): publishes every class of malformed sample on the input topics of
# phm-feature, phm-anomaly and phm-prognostics and reports what it sent and what the services counted.
# wide.idl: the same types with unbounded strings, for the over-long-string class (see wide.idl).
idlc_generate(TARGET phm_inject_wide_gen FILES wide.idl DEFAULT_EXTENSIBILITY final)
get_target_property(_phm_wide_sources phm_inject_wide_gen INTERFACE_SOURCES)
add_library(phm_inject_wide STATIC ${_phm_wide_sources})
target_include_directories(phm_inject_wide PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(phm_inject_wide PUBLIC CycloneDDS::ddsc)
target_compile_options(phm_inject_wide PRIVATE -w)

add_executable(phm-inject main.cpp)
target_link_libraries(phm-inject PRIVATE phm_common phm_inject_wide)
install(TARGETS phm-inject RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
