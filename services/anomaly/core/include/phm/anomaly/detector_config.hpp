// detector_config.hpp: configuration of an anomaly detector (paper §5.2 data-driven, §5.3 particle
// filter), its validation with a reason, and its JSON form (the keys are listed in docs/services/anomaly.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "phm/anomaly/cubic_map.hpp"
#include "phm/anomaly/exceedance_test.hpp"
#include "phm/anomaly/result.hpp"

namespace phm::anomaly {

enum class DetectorKind { kDataDriven, kParticleFilter };
std::string_view to_string(DetectorKind kind);  // "data" | "pf"
std::optional<DetectorKind> parse_detector_kind(std::string_view text);

// Which side of the baseline a fault moves the feature to (f1 rises with W_f; an impedance may fall).
enum class Tail { kUpper, kLower };
std::string_view to_string(Tail tail);  // "upper" | "lower"
std::optional<Tail> parse_tail(std::string_view text);

struct DetectorConfig {
  DetectorKind kind = DetectorKind::kDataDriven;
  // Both detectors: the first baseline_size finite feature values are assumed healthy (§5.2).
  std::size_t baseline_size = 100;
  double confidence_level = 0.95;  // detection when the confidence reaches this
  // Data-driven (§5.2).
  std::size_t window_size = 50;      // recent values compared with the baseline (trade-off: anomaly.md)
  double threshold_quantile = 0.95;  // the threshold covers this fraction of the baseline distribution
  Tail tail = Tail::kUpper;
  // 0: confidence_level is the level of each decision (P_H0 of one window, the paper's "type I fixed at
  // 5 %"). H > 0: the level of a whole healthy series over its first H decisions (exceedance_test.hpp,
  // series_level_confidence): the flag is raised only when no healthy series would have reached this many
  // exceedances in any of H windows with probability confidence_level. horizon_runs Monte Carlo
  // replications (with a fixed seed) compute that law once per configuration and process.
  std::size_t decision_horizon = 0;
  std::size_t horizon_runs = 20000;
  // Particle filter (§5.3).
  std::size_t particle_count = 500;
  CubicMap map;                          // Eq. 19
  bool calibrate_from_baseline = true;   // shift d so map(1) = baseline median; noise scale from MAD
  double measurement_noise_scale = 1.0;  // Student-t scale, feature units (when not calibrated)
  double student_t_dof = 4.0;            // heavy-tailed (non-Gaussian) feature noise
  double p_healthy_to_fault = 0.01;      // per sample
  double p_fault_to_healthy = 0.01;      // per sample
  double onset_max_fault_ratio = 0.1;    // a new fault starts with W_f ~ U(0, this)
  double process_noise_std = 0.01;       // random walk of W_f per sample
  double max_fault_ratio = 0.7;          // W_f is clamped to [0, this]; the map is checked over it
  std::uint64_t seed = 1;

  bool operator==(const DetectorConfig&) const = default;
};

enum class ConfigErrorReason {
  kBaselineSize,
  kConfidenceLevel,
  kWindowSize,
  kThresholdQuantile,
  kUndetectable,  // with this baseline, window and quantile the confidence can never reach the level
  kParticleCount,
  kMap,
  kNoise,
  kProbability,
  kFaultRatio,
  kJson,  // from_json only: malformed document, unknown key value
};

struct ConfigError {
  ConfigErrorReason reason;
  std::string message;
};

std::optional<ConfigError> validate(const DetectorConfig& config);

// The Monte Carlo law of the series-level confidence of a data-driven configuration (decision_horizon > 0).
SeriesLevelKey series_level_key(const DetectorConfig& config);

nlohmann::json to_json(const DetectorConfig& config);
// Missing keys keep their defaults; a present key of the wrong type or value is an error. The result is
// validated.
Result<DetectorConfig> detector_config_from_json(const nlohmann::json& j);

}  // namespace phm::anomaly
