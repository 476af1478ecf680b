# phm-sequencer: core library (missions, check schedule) and the service executable.
add_subdirectory(core)
add_library(phm_sequencer_node STATIC sequencer_node.cpp)
target_include_directories(phm_sequencer_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phm_sequencer_node PUBLIC phm_common phm_sequencer_core)
add_executable(phm-sequencer main.cpp)
target_link_libraries(phm-sequencer PRIVATE phm_sequencer_node)
install(TARGETS phm-sequencer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
