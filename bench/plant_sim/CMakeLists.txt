# Benchmarks of plant_sim/: one 1-second pre-flight test of the pair per iteration.
add_executable(phm_plant_sim_bench plant_sim_bench.cpp)
target_link_libraries(phm_plant_sim_bench PRIVATE phm_plant_sim benchmark::benchmark)
