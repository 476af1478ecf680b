// urgency.hpp: the fleet's order of urgency, one rule for phm-watch and phm-dashboard (whose page
// repeats it in dashboard.js for live updates): a valid RUL estimate first, the lowest median first;
// then a detected fault; then the rest. Rows of equal rank are ordered by actuator id.
#pragma once

#include <optional>
#include <utility>

namespace phm::urgency {

// The rank of one actuator; a lower rank is more urgent.
inline std::pair<int, double> rank(bool rul_valid, std::optional<double> rul_p50_h, bool detected) {
  if (rul_valid && rul_p50_h) return {0, *rul_p50_h};
  if (detected) return {1, 0.0};
  return {2, 0.0};
}

}  // namespace phm::urgency
