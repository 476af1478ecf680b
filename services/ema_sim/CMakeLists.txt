# phm-ema-sim: core library (scenarios, degradation) and the simulator executable.
add_subdirectory(core)
add_library(phm_ema_sim_node STATIC ema_sim_node.cpp)
target_include_directories(phm_ema_sim_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phm_ema_sim_node PUBLIC phm_common phm_ema_sim_core phm_plant_sim)
add_executable(phm-ema-sim main.cpp)
target_link_libraries(phm-ema-sim PRIVATE phm_ema_sim_node phm_feature_core)
install(TARGETS phm-ema-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
