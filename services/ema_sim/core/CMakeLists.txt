# phm_ema_sim_core: scenario files and the degradation law between tests; no DDS.
add_library(phm_ema_sim_core STATIC src/scenario.cpp src/degradation.cpp)
target_include_directories(phm_ema_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(phm_ema_sim_core PUBLIC phm_plant_sim nlohmann_json::nlohmann_json)
