# Google Benchmark of the prognoser hot paths (docs/performance.md, section "Prognostics (particle filter)").
add_executable(bench_prognostics prognoser_bench.cpp)
target_include_directories(bench_prognostics PRIVATE ${PROJECT_SOURCE_DIR}/tests/prognostics)
target_link_libraries(bench_prognostics PRIVATE phm_prognostics_core benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(bench_prognostics
                           PRIVATE PHM_DEPLOYED_PROGNOSTICS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/prognostics.json")
target_link_libraries(bench_prognostics PRIVATE nlohmann_json::nlohmann_json)
