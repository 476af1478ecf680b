# phm-feature: core library (core/) and the service executable.
add_subdirectory(core)
# phm_feature_sample: the feature table's phm_FeatureSample members (header only), for the three nodes.
add_library(phm_feature_sample INTERFACE)
target_include_directories(phm_feature_sample INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/sample/include)
target_link_libraries(phm_feature_sample INTERFACE phm_idl phm_feature_core)
add_library(phm_feature_node STATIC feature_node.cpp)
target_include_directories(phm_feature_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phm_feature_node PUBLIC phm_common phm_feature_core phm_feature_sample)
add_executable(phm-feature main.cpp)
target_link_libraries(phm-feature PRIVATE phm_feature_node)
install(TARGETS phm-feature RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
