// degradation.cpp: see degradation.hpp.
#include "phm/ema_sim/degradation.hpp"

#include "phm/plant_sim/exposure.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace phm::ema_sim {

DegradationLaw default_law() {
  DegradationLaw law;
  law.beta_per_h = 0.038;
  return law;
}

ActuatorHealth ActuatorHealth::initial(const ActuatorScenario& s) {
  ActuatorHealth h;
  if (s.fault_phase) h.health.fault_ratio[static_cast<std::size_t>(*s.fault_phase)] = s.initial_fault_ratio;
  h.health.magnet_health = s.magnet_health;
  h.health.efficiency_factor = s.efficiency_factor;
  return h;
}

namespace {
std::string hex(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}
double unhex(const nlohmann::json& j) { return std::strtod(j.get<std::string>().c_str(), nullptr); }
}  // namespace

std::string ActuatorHealth::serialize() const {
  nlohmann::json j;
  j["fault_ratio"] = {hex(health.fault_ratio[0]), hex(health.fault_ratio[1]), hex(health.fault_ratio[2])};
  j["magnet_health"] = hex(health.magnet_health);
  j["efficiency_factor"] = hex(health.efficiency_factor);
  j["winding_temp_c"] = hex(winding_temp_c);
  j["applied_through_mission"] = applied_through_mission ? nlohmann::json(*applied_through_mission)
                                                         : nlohmann::json(nullptr);
  j["operated_h"] = hex(operated_h);
  j["mean_winding_temp_last_segment_c"] = hex(mean_winding_temp_last_segment_c);
  return j.dump();
}

util::Result<ActuatorHealth> ActuatorHealth::deserialize(const std::string& text) try {
  const nlohmann::json j = nlohmann::json::parse(text);
  ActuatorHealth h;
  for (std::size_t i = 0; i < 3; ++i) h.health.fault_ratio[i] = unhex(j.at("fault_ratio").at(i));
  h.health.magnet_health = unhex(j.at("magnet_health"));
  h.health.efficiency_factor = unhex(j.at("efficiency_factor"));
  h.winding_temp_c = unhex(j.at("winding_temp_c"));
  if (!j.at("applied_through_mission").is_null())
    h.applied_through_mission = j.at("applied_through_mission").get<uint32_t>();
  h.operated_h = unhex(j.at("operated_h"));
  h.mean_winding_temp_last_segment_c = unhex(j.at("mean_winding_temp_last_segment_c"));
  return h;
} catch (const std::exception& e) {  // JSON errors and bad numbers
  return util::Result<ActuatorHealth>::failure(std::string("malformed actuator health: ") + e.what());
}

void apply_segment(ActuatorHealth& state, const ActuatorScenario& scenario, const DegradationLaw& law,
                   const plant::PlantParams& params, const SegmentInput& seg) {
  // Eq. 4 and the Arrhenius factor e^{α T̄} of every sub-segment (exposure.hpp, T_ref = 0 °C), the walk the
  // prognoser's exposure makes with its nominal α.
  const plant::ArrheniusLaw arrhenius{law.alpha_per_c, 0.0, law.substeps_per_segment};
  const plant::SegmentExposure e = plant::walk_segment(
      params, arrhenius, seg.flight(), state.winding_temp_c, [&](double dt_h, double, double factor) {
        if (!scenario.fault_phase) return;
        // Eq. 7 over the sub-segment, at its mean winding temperature: γ = β e^{α T̄}.
        const double gamma = law.beta_per_h * scenario.degradation_speed * factor;
        double& wf = state.health.fault_ratio[static_cast<std::size_t>(*scenario.fault_phase)];
        wf = std::min(0.95, wf * std::exp(gamma * dt_h));
      });
  state.operated_h += seg.duration_h;
  state.mean_winding_temp_last_segment_c = e.mean_winding_temp_c;
}

std::size_t apply_missions(ActuatorHealth& state, const ActuatorScenario& scenario, const DegradationLaw& law,
                           const plant::PlantParams& params, const std::vector<SegmentInput>& segments) {
  std::size_t applied = 0;
  std::optional<uint32_t> newest = state.applied_through_mission;
  for (const SegmentInput& seg : segments) {
    if (state.applied_through_mission && seg.mission <= *state.applied_through_mission) continue;
    apply_segment(state, scenario, law, params, seg);
    ++applied;
    newest = newest ? std::max(*newest, seg.mission) : seg.mission;
  }
  state.applied_through_mission = newest;
  return applied;
}

}  // namespace phm::ema_sim
