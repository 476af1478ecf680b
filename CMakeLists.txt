# phm: prognostics and health management for active-active flight-control EMAs over DDS.
cmake_minimum_required(VERSION 3.25)
project(phm VERSION 0.1.0 DESCRIPTION "EMA prognostics and health management over DDS"
        LANGUAGES C CXX)   # C: idlc generates .c type descriptors

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# PHM_SANITIZE: OFF, address (ASan + UBSan; ON means the same) or thread (TSan). `./phm test --sanitize
# address|thread` builds into build-asan / build-tsan and runs the suite with tests/sanitizers/ options.
set(PHM_SANITIZE OFF CACHE STRING "OFF, address (ASan + UBSan) or thread (TSan)")
set_property(CACHE PHM_SANITIZE PROPERTY STRINGS OFF address thread)
option(PHM_BUILD_BENCH "Build the benchmarks in bench/" ON)
add_compile_options(-Wall -Wextra)
if(PHM_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  # GCC's target_clones dispatch is an ifunc resolver, which the dynamic loader runs while it relocates
  # the executable, before libtsan is ready; TSan instruments the resolver (__tsan_func_entry) and the
  # process dies with SIGSEGV before main (GCC 12, also with no_sanitize). So the TSan build compiles the
  # feature loops for the baseline only (services/feature/core/src/lanes.hpp); that both variants give
  # the same features is shown in the plain build (feature_isa_identity).
  add_compile_definitions(PHM_FEATURE_BASELINE_ONLY)
elseif(PHM_SANITIZE STREQUAL "address" OR PHM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
# All executables in one folder: the integration tests and ./phm find them there.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# SUNDIALS is found in plant_sim/, its only user.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(GTest REQUIRED)
if(PHM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

enable_testing()

# Every part below owns its own CMakeLists.txt; see docs/architecture.md for the layout.
add_subdirectory(idl)
add_subdirectory(common)
if(NOT plant_sim IN_LIST PHM_SKIP_AREAS)
  add_subdirectory(plant_sim)
endif()
add_subdirectory(services)
add_subdirectory(tools)
add_subdirectory(tests)
if(PHM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(deploy)
