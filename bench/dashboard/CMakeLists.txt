# bench/dashboard: phm-dashboard under live-connection load (docs/services/dashboard.md, "Load").
add_executable(bench_dashboard_sse sse_load_bench.cpp)
target_link_libraries(bench_dashboard_sse PRIVATE phm_common)
target_include_directories(bench_dashboard_sse PRIVATE ${PROJECT_SOURCE_DIR}/tests/dashboard)
target_compile_definitions(bench_dashboard_sse PRIVATE
  PHM_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
  PHM_DDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/dds/cyclone-loopback.xml")
add_dependencies(bench_dashboard_sse phm-dashboard)
