// scenario.hpp: a seeded degradation scenario for one surface (issue 4, paper §5.1 and §7).
//
// Format: plain text, one `key = value` per line, `#` comments, `[actuator ID]` sections. Every
// error names the file and line, so an operator can fix a scenario without guessing.
//
//   seed = 17
//   surface = aileron_l
//   [actuator ema_l1]
//   fault_phase = a            # which phase degrades (a, b, c) or none
//   degradation_speed = 1.0    # multiplies β of Eq. 7 (the lives of the 20 data sets differ by it)
//   initial_fault_ratio = 1e-4 # W_f,0 of Eq. 7
//   magnet_health = 0.7        # optional second fault (§7): 30 % magnet degradation
//   efficiency_factor = 1.0    # optional second fault (§7): transmission efficiency loss
//   [actuator ema_l2]
//   fault_phase = none
#pragma once

#include <cstdint>
#include <map>
#include "phm/util/result.hpp"

#include <optional>
#include <string>
#include <vector>

namespace phm::ema_sim {

struct ActuatorScenario {
  std::string id;
  std::optional<int> fault_phase;  // 0, 1, 2 for a, b, c; nullopt: healthy windings
  double degradation_speed = 1.0;
  double initial_fault_ratio = 1e-4;
  double magnet_health = 1.0;
  double efficiency_factor = 1.0;
};

struct Scenario {
  std::string name;
  uint64_t seed = 1;
  std::string surface = "aileron_l";
  std::vector<ActuatorScenario> actuators;
  const ActuatorScenario* find(const std::string& id) const;
};

// The scenario, or the reason it is refused ("SOURCE:LINE: what").
[[nodiscard]] util::Result<Scenario> parse_scenario(const std::string& text, const std::string& source_name);
[[nodiscard]] util::Result<Scenario> load_scenario(const std::string& path);

}  // namespace phm::ema_sim
