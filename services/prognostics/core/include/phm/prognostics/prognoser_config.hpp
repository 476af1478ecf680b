// Configuration of the prognoser: one struct with typed defaults, validated at the edge (the service parses
// JSON once with parse_prognoser_config; no string keys are read inside the algorithms).
#pragma once

#include "phm/prognostics/degradation_model.hpp"
#include "phm/prognostics/particle_filter.hpp"
#include "phm/prognostics/predictor.hpp"
#include "phm/util/result.hpp"

#include <nlohmann/json_fwd.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace phm::prognostics {

// A feature at the same time as the previous one: the post-flight check of a mission and the
// pre-flight check of the next are at the same operating time (no flight in between).
enum class RepeatedTimePolicy {
  kMeasurementUpdate,  // a second measurement of the same state: weights updated, no propagation
  kReject,             // refused with RejectReason::kRepeatedTime
};

// The scale in which the degradation model (Eq. 24), the filter (Eq. 20–22) and the hazard zone (Eq. 23)
// work. kLog: y = ln(max(feature, log_floor)), for a feature whose noise is multiplicative (its spread
// grows in proportion to its value, as fv's does on our plant: docs/services/prognostics.md), which the
// log makes additive and of constant variance; the hazard zone is still given in feature units.
enum class FeatureScale { kLinear, kLog };

// An optional monotone map from the feature to the fault ratio W_f it indicates (the inverse of Eq. 19,
// tabulated from the §4.1 plant grid: the geometric mean feature at each W_f level). With feature_scale
// "log" and a map, the model works on ln Ŵ_f(feature): Eq. 7 makes ln W_f grow about linearly in time,
// which Eq. 24 extrapolates far better than the feature's own accelerating rise. Between knots Ŵ_f is
// interpolated linearly in (ln feature, ln W_f) (a local power law), beyond them the end segments'
// power laws continue.
struct HealthMap {
  std::vector<double> feature;      // strictly increasing, > 0
  std::vector<double> fault_ratio;  // strictly increasing, > 0, same size (>= 2 knots when not empty)
  [[nodiscard]] bool empty() const { return feature.empty(); }
  [[nodiscard]] double log_fault_ratio(double feature_value) const;   // ln Ŵ_f, feature_value > 0
  [[nodiscard]] double feature_at_log(double log_fault_ratio) const;  // the inverse
};

struct PrognoserConfig {
  RepeatedTimePolicy repeated_time = RepeatedTimePolicy::kMeasurementUpdate;
  FeatureScale scale = FeatureScale::kLinear;
  double log_floor = 1e-12;         // kLog: features below are taken at this value (feature units, > 0)
  HealthMap health_map{};           // kLog only: work on ln Ŵ_f(feature) instead of ln feature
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
  // A feature value in the model's scale, and back (kLinear: the identity).
  [[nodiscard]] double to_model(double feature) const {
    if (scale == FeatureScale::kLinear) return feature;
    const double x = std::max(feature, log_floor);
    return health_map.empty() ? std::log(x) : health_map.log_fault_ratio(x);
  }
  [[nodiscard]] double from_model(double y) const {
    if (scale == FeatureScale::kLinear) return y;
    return health_map.empty() ? std::exp(y) : health_map.feature_at_log(y);
  }
  // The hazard zone in the model's scale.
  [[nodiscard]] HazardZone model_hazard() const { return HazardZone{to_model(hazard.lower), to_model(hazard.upper)}; }
};

// JSON (flat keys, see docs/services/prognostics.md): missing keys keep their defaults, unknown keys and
// wrong types are errors. Returns the config or the reason it was rejected.
[[nodiscard]] util::Result<PrognoserConfig> parse_prognoser_config(const nlohmann::json& j);
// Flat JSON of every key (the inverse of parse_prognoser_config; doubles round-trip exactly).
[[nodiscard]] nlohmann::json prognoser_config_to_json(const PrognoserConfig& config);

}  // namespace phm::prognostics
