// life.cpp: see life.hpp.
#include "phm/ema_sim/life.hpp"

#include "phm/sequencer/mission.hpp"

#include <algorithm>
#include <cmath>

namespace phm::ema_sim {

LifeResult life_of(const ActuatorScenario& actuator, uint64_t mission_seed, const DegradationLaw& law,
                   const plant::PlantParams& params, const LifeOptions& options) {
  LifeResult r;
  ActuatorHealth state = ActuatorHealth::initial(actuator);
  sequencer::MissionPlanner planner(mission_seed);
  const auto wf = [&] { return *std::max_element(state.health.fault_ratio.begin(), state.health.fault_ratio.end()); };
  double temp_hours = 0.0;
  while (r.flight_hours < options.max_hours) {
    const sequencer::Mission m = planner.next();
    // apply_missions() applies each segment of a new mission through apply_segment(); here one
    // segment at a time, to weight the winding temperature by time.
    for (const sequencer::Segment& s : m.flight) {
      apply_segment(state, actuator, law, params,
                    SegmentInput{s.duration_h, s.ambient_start_c, s.ambient_end_c, s.load_fraction, s.mission});
      temp_hours += state.mean_winding_temp_last_segment_c * s.duration_h;
    }
    state.applied_through_mission = m.index;
    r.flight_hours += m.duration_h();
    ++r.missions;
    if (wf() >= options.end_of_life_fault_ratio) {
      r.life_h = r.flight_hours;
      break;
    }
  }
  r.final_fault_ratio = wf();
  r.mean_winding_temp_c = r.flight_hours > 0.0 ? temp_hours / r.flight_hours : 0.0;
  if (actuator.fault_phase && actuator.degradation_speed > 0.0 && r.flight_hours > 0.0) {
    r.mean_arrhenius_factor = std::log(r.final_fault_ratio / actuator.initial_fault_ratio) /
                              (law.beta_per_h * actuator.degradation_speed * r.flight_hours);
  }
  return r;
}

}  // namespace phm::ema_sim
