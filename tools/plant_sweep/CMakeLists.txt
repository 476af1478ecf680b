# W_f study and integrator comparisons (docs/plant-model.md): the plant with the feature service's core.
add_executable(phm_plant_sweep plant_sweep.cpp)
target_link_libraries(phm_plant_sweep PRIVATE phm_plant_sim phm_feature_core)
