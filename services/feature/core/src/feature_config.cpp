// feature_config.cpp: see feature_config.hpp.
#include "phm/feature/feature_config.hpp"

#include <limits>
#include <optional>
#include <string>

namespace phm::feature {

void FeatureConfig::declare(service::Parameters& p) {
  p.add("min_samples", limits.min_samples, "samples per phase a window needs at least")
      .check(
          [this](const std::size_t& n) -> std::optional<std::string> {
            if (n < 2 || n > limits.max_samples) return "must be at least 2 and at most max_samples";
            return std::nullopt;
          },
          "2 … max_samples");
  p.add("max_samples", limits.max_samples, "samples per phase a window may have at most");
  p.add("allowed_actuators", limits.allowed_actuators, "actuator ids accepted ([]: any printable id)");
  p.add("max_tracked_actuators", limits.max_tracked_actuators, "actuators whose test ids are tracked, at most");
  p.add("v_off_v", options.v_off_v, "V_off of Eq. 28, V")
      .check(
          [](const double& v) -> std::optional<std::string> {
            if (!(v > 0.0)) return "must be positive";
            return std::nullopt;
          },
          "> 0");
  p.add("min_cycles", options.min_cycles, "electrical cycles a window needs for the sequence features");
  processing.declare_store(p);
  p.add("max_queued_windows", max_queued_windows, "windows received and not yet taken, at most (0: unlimited)")
      .range(0, std::numeric_limits<int32_t>::max());
  p.add("workers", workers, "threads computing features, the loop's included (0: one per CPU, at most 8)").range(0, 64);
  p.add("batch", batch, "windows taken per loop wake-up").range(1, 1024);
}

}  // namespace phm::feature
