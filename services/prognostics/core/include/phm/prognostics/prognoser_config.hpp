// Configuration of the prognoser: one struct with typed defaults, validated at the edge (the service parses
// JSON once with parse_prognoser_config; no string keys are read inside the algorithms).
#pragma once

#include "phm/prognostics/degradation_model.hpp"
#include "phm/prognostics/particle_filter.hpp"
#include "phm/prognostics/predictor.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <optional>
#include <string>

namespace phm::prognostics {

// A feature at the same time as the previous one: the post-flight check of a mission and the
// pre-flight check of the next are at the same operating time (no flight in between).
enum class RepeatedTimePolicy {
  kMeasurementUpdate,  // a second measurement of the same state: weights updated, no propagation
  kReject,             // refused with RejectReason::kRepeatedTime
};

struct PrognoserConfig {
  RepeatedTimePolicy repeated_time = RepeatedTimePolicy::kMeasurementUpdate;
  std::size_t window_size = 100;    // N, moving window of the model tuning (§6; §7 discusses 30)
  std::size_t min_fit_points = 30;  // the filter starts once the window holds this many samples
  double min_noise_std = 1e-6;      // floor of σ_y, feature units
  ModelFitOptions fit{};
  ParticleFilterOptions filter{};
  HazardZone hazard{};
  PredictorOptions prediction{};

  // Every invalid setting, with its reason; empty when valid.
  [[nodiscard]] std::optional<std::string> validate() const;
  // Convenience: a hard threshold H_lb = H_up = value.
  PrognoserConfig& with_threshold(double value) {
    hazard.lower = hazard.upper = value;
    return *this;
  }
};

// JSON (flat keys, see docs/services/prognostics.md): missing keys keep their defaults, unknown keys and
// wrong types are errors. Returns the config or the reason it was rejected.
struct ConfigParseResult {
  std::optional<PrognoserConfig> config;
  std::string error;
};
[[nodiscard]] ConfigParseResult parse_prognoser_config(const nlohmann::json& j);
// Flat JSON of every key (the inverse of parse_prognoser_config; doubles round-trip exactly).
[[nodiscard]] nlohmann::json prognoser_config_to_json(const PrognoserConfig& config);

}  // namespace phm::prognostics
