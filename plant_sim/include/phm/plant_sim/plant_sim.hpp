// Umbrella header of the EMA pair plant model (issue 3).
#pragma once

#include "phm/plant_sim/actuator_model.hpp"
#include "phm/plant_sim/cosim.hpp"
#include "phm/plant_sim/pair_test.hpp"
#include "phm/plant_sim/params.hpp"
#include "phm/plant_sim/test_plan.hpp"
#include "phm/plant_sim/thermal.hpp"
#include "phm/plant_sim/types.hpp"
