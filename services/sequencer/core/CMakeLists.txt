# phm_sequencer_core: the mission profile (§5.1) and the check schedule (§4); no DDS.
add_library(phm_sequencer_core STATIC src/mission.cpp src/check_schedule.cpp)
target_include_directories(phm_sequencer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(phm_sequencer_core PUBLIC nlohmann_json::nlohmann_json)
