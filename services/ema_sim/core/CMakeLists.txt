# phm_ema_sim_core: scenario files, the degradation law between tests and the offline life of a
# scenario (with the sequencer's mission planner); no DDS.
add_library(phm_ema_sim_core STATIC src/scenario.cpp src/degradation.cpp src/life.cpp src/test_command.cpp)
target_include_directories(phm_ema_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(phm_ema_sim_core PUBLIC phm_plant_sim phm_sequencer_core nlohmann_json::nlohmann_json)
