# phm-dashboard: the fleet dashboard over HTTP (core: the fleet model and the live-update hub, with
# no DDS nor HTTP; the node: DDS readers and the cpp-httplib server; main: the command line).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # Debian 12: libcpp-httplib-dev 0.11

set(_web fleet.html actuator.html dashboard.js dashboard.css)
list(TRANSFORM _web PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/)
set(_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
string(REPLACE ";" "|" _web_arg "${_web}")  # one argument: a ;-list would split the command
add_custom_command(OUTPUT ${_assets_cpp}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${_assets_cpp}" "-DFILES=${_web_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  DEPENDS ${_web} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  COMMENT "Embedding the dashboard's web assets" VERBATIM)

add_library(phm_dashboard_core STATIC core/src/fleet_model.cpp core/src/event_hub.cpp ${_assets_cpp})
target_include_directories(phm_dashboard_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(phm_dashboard_core PUBLIC phm_common phm_feature_sample)

# The only translation unit that includes httplib.h.
add_executable(phm-dashboard main.cpp dashboard_node.cpp)
target_link_libraries(phm-dashboard PRIVATE phm_dashboard_core PkgConfig::CPP_HTTPLIB)
install(TARGETS phm-dashboard RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
