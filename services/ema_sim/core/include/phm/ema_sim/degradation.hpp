// degradation.hpp: the growth of the turn-to-turn short between tests (paper §3.1 Eq. 6-7, §5.1).
//
// For each flight segment the winding temperature follows the thermal model of Eq. 4 (closed form in
// plant_sim/thermal.hpp) with the segment's ambient, varying linearly over the segment (§5.1), and
// the phase current needed to hold the segment's mean load. The segment is cut into sub-segments;
// on each, Eq. 7 advances the fault ratio of the degrading phase:
//   W_f(t + Δt) = W_f(t) · exp(γ Δt),   γ = β · exp(α · T_w)
// α = ln 2 / 10 K⁻¹ is the insulation-ageing rule of thumb (the rate doubles every 10 °C); β =
// 0.038 h⁻¹ puts the life to W_f = 0.6 at degradation speed 1 at about 430 flight hours with the
// §5.1 missions (378 .. 497 h over 20 mission seeds), the middle of the 300 .. 600 h of the paper's
// data sets; a scenario's degradation_speed multiplies β (docs/services/ema-sim.md, "Lives").
#pragma once

#include "phm/ema_sim/scenario.hpp"
#include "phm/plant_sim/exposure.hpp"
#include "phm/plant_sim/params.hpp"
#include "phm/plant_sim/types.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace phm::ema_sim {

struct DegradationLaw {
  double alpha_per_c = 0.06931471805599453;  // ln 2 / 10 °C
  double beta_per_h = 0.0;                   // 0: the default of default_law()
  int substeps_per_segment = 12;
};
DegradationLaw default_law();

// A flown segment with its mission (load_fraction: of the actuator's nominal force).
using SegmentInput = plant::ReportedSegment;

// The health of one simulated actuator and what is needed to continue it after a restart.
struct ActuatorHealth {
  plant::HealthState health;
  double winding_temp_c = 20.0;
  std::optional<uint32_t> applied_through_mission;  // segments of missions up to this are applied
  double operated_h = 0.0;
  double mean_winding_temp_last_segment_c = 20.0;

  static ActuatorHealth initial(const ActuatorScenario& scenario);
  std::string serialize() const;
  // The state from serialize()'s text, or the reason it is refused.
  [[nodiscard]] static util::Result<ActuatorHealth> deserialize(const std::string& text);
};

// Applies one segment's thermal history and fault growth.
void apply_segment(ActuatorHealth& state, const ActuatorScenario& scenario, const DegradationLaw& law,
                   const plant::PlantParams& params, const SegmentInput& segment);

// Applies the segments of every mission not applied yet, each mission once: a retried test carries
// the same segments again and they must not age the windings twice. Returns the segments applied.
std::size_t apply_missions(ActuatorHealth& state, const ActuatorScenario& scenario, const DegradationLaw& law,
                           const plant::PlantParams& params, const std::vector<SegmentInput>& segments);

}  // namespace phm::ema_sim
