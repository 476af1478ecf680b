# phm_feature_core: pure feature extraction and window validation (no DDS, no database).
set(_phm_feature_core_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/src/window_validation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/test_id_tracker.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/symmetrical_components.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/features.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/window_cdr.cpp)
add_library(phm_feature_core STATIC ${_phm_feature_core_sources} ${CMAKE_CURRENT_SOURCE_DIR}/src/feature_config.cpp)
add_library(phm::feature_core ALIAS phm_feature_core)
target_include_directories(phm_feature_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(phm_feature_core PUBLIC cxx_std_20)
target_link_libraries(phm_feature_core PUBLIC phm_util phm_parameters nlohmann_json::nlohmann_json PRIVATE Eigen3::Eigen)

# The libFuzzer test in tests/feature/ recompiles these sources with clang and the fuzzer runtime.
set_property(GLOBAL PROPERTY PHM_FEATURE_CORE_SOURCES ${_phm_feature_core_sources})
# The include dirs of the core and of what it uses (header-only phm::util), for the out-of-CMake fuzz build.
set_property(GLOBAL PROPERTY PHM_FEATURE_CORE_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/common/util/include)
