# phm-anomaly: core library (core/) and the service executable.
add_subdirectory(core)
add_library(phm_anomaly_node STATIC anomaly_node.cpp)
target_include_directories(phm_anomaly_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phm_anomaly_node PUBLIC phm_common phm_anomaly_core phm_feature_sample)
add_executable(phm-anomaly main.cpp)
target_link_libraries(phm-anomaly PRIVATE phm_anomaly_node)
install(TARGETS phm-anomaly RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
