# phm-watch: the operator's terminal view (core: the fleet model and its rendering).
add_library(phm_watch_core STATIC core/src/fleet_view.cpp)
target_include_directories(phm_watch_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(phm_watch_core PUBLIC phm_common)

add_executable(phm-watch main.cpp)
target_link_libraries(phm-watch PRIVATE phm_watch_core)
install(TARGETS phm-watch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
