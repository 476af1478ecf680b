# plant_sim: the high-fidelity EMA pair model (issue 3). Pure library, no DDS.
find_package(SUNDIALS 6 REQUIRED)

# The parameters and the thermal model alone (Eq. 4, exposure.hpp): the simulator's fault growth and the
# prognoser's exposure share them, and the prognoser needs nothing else of the plant.
add_library(phm_plant_thermal STATIC src/params.cpp src/thermal.cpp)
target_include_directories(phm_plant_thermal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(phm_plant_thermal PUBLIC Eigen3::Eigen phm::util PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(phm_plant_thermal PUBLIC cxx_std_20)
set_target_properties(phm_plant_thermal PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(phm_plant_sim STATIC
  src/test_plan.cpp
  src/actuator_model.cpp
  src/sundials_solvers.cpp
  src/exponential_partition.cpp
  src/exponential_rk.cpp
  src/normal_variate.cpp
  src/plant_system.cpp
  src/pair_test.cpp
  src/cosim.cpp)
target_include_directories(phm_plant_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(phm_plant_sim
  PUBLIC Eigen3::Eigen phm_plant_thermal
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared nlohmann_json::nlohmann_json)
target_compile_features(phm_plant_sim PUBLIC cxx_std_20)
set_target_properties(phm_plant_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Location of the documented parameter file, for tools and tests.
set(PHM_PLANT_PARAMS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/params CACHE INTERNAL "plant_sim parameter files")

