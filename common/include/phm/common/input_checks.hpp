// input_checks.hpp: the checks of an actuator id from the bus that every processing service makes
// (phm-feature has its own, in phm_feature_core, with the same rules and reason keys).
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace phm::checks {

struct Refusal {
  std::string key;  // stable snake_case reason, as in ServiceStatus.last_rejection
  std::string why;
};

// Empty, not printable ASCII (the id ends up in logs and database keys), or, when `allowed` is not
// empty, not in it. The IDL bounds the length (kMaxIdLength).
inline std::optional<Refusal> check_actuator_id(std::string_view id, const std::vector<std::string>& allowed) {
  if (id.empty()) return Refusal{"empty_actuator_id", "no actuator id"};
  if (!std::all_of(id.begin(), id.end(), [](char ch) { return ch > 0x20 && ch < 0x7f; })) {
    return Refusal{"actuator_id_not_printable", "actuator id contains a space, control or non-ASCII character"};
  }
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), id) == allowed.end()) {
    return Refusal{"unknown_actuator", "actuator '" + std::string(id) + "' is not in the configured list"};
  }
  return std::nullopt;
}

}  // namespace phm::checks
