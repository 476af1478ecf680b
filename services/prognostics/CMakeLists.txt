# phm-prognostics: core library (core/) and the service executable.
add_subdirectory(core)
add_library(phm_prognostics_node STATIC prognostics_node.cpp)
target_include_directories(phm_prognostics_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phm_prognostics_node PUBLIC phm_common phm_prognostics_core phm_feature_sample)
add_executable(phm-prognostics main.cpp)
target_link_libraries(phm-prognostics PRIVATE phm_prognostics_node)
install(TARGETS phm-prognostics RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
