// Offline API: one §4 pre-/post-flight test of the active-active pair (no DDS).
#pragma once

#include <string>

#include "phm/plant_sim/params.hpp"
#include "phm/plant_sim/test_plan.hpp"
#include "phm/plant_sim/types.hpp"

namespace phm::plant {

// One 1-second test: the "monitored" actuator follows the position ramp, the "opposing" one is
// force-controlled; both windows are acquired over the last 0.5 s. Invert the roles by calling
// it again with the health states swapped. options.execution selects monolithic or in-process
// co-simulation. Throws std::invalid_argument for inconsistent inputs.
PairTestResult run_pair_test(const PlantParams& params, const HealthState& monitored, const HealthState& opposing,
                             const TestOptions& options);

// Monolithic run of an already drawn plan (both actuators and the surface in one ODE system).
PairTestResult run_pair_test_monolithic(const PairTestPlan& plan, bool energy_audit = false);

// Writes the sampled waveforms (Fig. 3): one row per sample, columns
// t_s, mon_i_a, mon_i_b, mon_i_c, mon_v_a.., mon_ihat_a.., opp_i_a, ... Throws on I/O failure.
void write_waveforms_csv(const PairTestResult& result, const std::string& path);

}  // namespace phm::plant
