# common: the DDS RAII layer, named QoS profiles, topic bindings, the service skeleton and the
# embedded state store, shared by every executable.
# phm_parameters: declared parameters and the processing services' shared options, without DDS: the
# cores' service configurations declare their keys with it.
add_library(phm_parameters STATIC src/parameters.cpp src/processing_options.cpp)
target_include_directories(phm_parameters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(phm_parameters PUBLIC cxx_std_20)
target_link_libraries(phm_parameters PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json)

add_library(phm_common STATIC
  src/child_process.cpp
  src/processing_node.cpp
  src/service.cpp
  src/state_store.cpp
  src/json_io.cpp)
target_include_directories(phm_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(phm_common PUBLIC
  phm_parameters phm_idl CycloneDDS::ddsc spdlog::spdlog CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE SQLite::SQLite3 PkgConfig::SYSTEMD)

# phm_util: header-only helpers without dependencies, for the pure core libraries too.
add_library(phm_util INTERFACE)
add_library(phm::util ALIAS phm_util)
target_include_directories(phm_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/util/include)
