// life.hpp: the life of a scenario's degrading actuator, computed without the plant (issue 4, §5.1).
//
// The same path as a run of the fleet: the sequencer's mission planner (seeded with the scenario's
// seed, as tools/demo.sh passes it) draws the missions of §5.1, and each mission's take-off, cruise
// and landing segments age the windings once through apply_missions() (Eq. 4 winding temperature,
// Eq. 7 growth). The sequencer ends a run at the first check whose ground truth shows
// W_f >= end_of_life; the truth of the first check after a flight carries the flight's ageing, so
// the life is the flight hours at the end of the mission in which W_f crosses the threshold.
#pragma once

#include "phm/ema_sim/degradation.hpp"
#include "phm/ema_sim/scenario.hpp"

#include <cstdint>
#include <optional>

namespace phm::ema_sim {

struct LifeOptions {
  double end_of_life_fault_ratio = 0.6;  // §6.1
  double max_hours = 5000.0;             // give up beyond this (a healthy or very slow actuator)
};

struct LifeResult {
  std::optional<double> life_h;  // flight hours to W_f >= end of life; nullopt if not within max_hours
  uint32_t missions = 0;         // missions flown
  double flight_hours = 0.0;     // hours flown (= life_h when reached)
  double final_fault_ratio = 0.0;
  double mean_winding_temp_c = 0.0;  // time-weighted over the flight segments
  // ln(W_f / W_f,0) / (β · speed · hours): the life-mean of e^{α T_w} (Eq. 7); 0 for a healthy actuator.
  double mean_arrhenius_factor = 0.0;
};

// The life of `actuator` of `scenario` with the missions drawn from `mission_seed`.
LifeResult life_of(const ActuatorScenario& actuator, uint64_t mission_seed, const DegradationLaw& law,
                   const plant::PlantParams& params, const LifeOptions& options = {});

}  // namespace phm::ema_sim
