// detector_config.cpp: validation and JSON form of DetectorConfig.
#include "phm/anomaly/detector_config.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "phm/anomaly/exceedance_test.hpp"

namespace phm::anomaly {

std::string_view to_string(DetectorKind kind) { return kind == DetectorKind::kDataDriven ? "data" : "pf"; }
std::optional<DetectorKind> parse_detector_kind(std::string_view text) {
  if (text == "data") return DetectorKind::kDataDriven;
  if (text == "pf") return DetectorKind::kParticleFilter;
  return std::nullopt;
}
std::string_view to_string(Tail tail) { return tail == Tail::kUpper ? "upper" : "lower"; }
std::optional<Tail> parse_tail(std::string_view text) {
  if (text == "upper") return Tail::kUpper;
  if (text == "lower") return Tail::kLower;
  return std::nullopt;
}

namespace {

ConfigError error(ConfigErrorReason r, std::string m) { return {r, std::move(m)}; }
bool in_open_unit(double x) { return std::isfinite(x) && x > 0.0 && x < 1.0; }
bool is_probability(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

std::optional<ConfigError> validate_data_driven(const DetectorConfig& c) {
  if (c.window_size < 1 || c.window_size > 100000) {
    return error(ConfigErrorReason::kWindowSize, "window_size must be in [1, 100000]");
  }
  if (!in_open_unit(c.threshold_quantile)) {
    return error(ConfigErrorReason::kThresholdQuantile, "threshold_quantile must be in (0, 1)");
  }
  // The threshold is the j-th smallest baseline value, j = ceil(q (N + 1)); it must exist.
  if (std::ceil(c.threshold_quantile * static_cast<double>(c.baseline_size + 1)) >
      static_cast<double>(c.baseline_size)) {
    return error(ConfigErrorReason::kThresholdQuantile, "threshold_quantile " + std::to_string(c.threshold_quantile) +
                                                            " needs a baseline larger than " +
                                                            std::to_string(c.baseline_size));
  }
  if (c.decision_horizon > 1000000) {
    return error(ConfigErrorReason::kWindowSize, "decision_horizon must be in [0, 1000000]");
  }
  if (c.decision_horizon > 0 &&
      (c.horizon_runs < 1000 || c.horizon_runs > 10000000 ||
       static_cast<double>(c.horizon_runs) * static_cast<double>(c.decision_horizon) > 1e10)) {
    return error(ConfigErrorReason::kWindowSize,
                 "horizon_runs must be in [1000, 10000000] and horizon_runs * decision_horizon at most 1e10");
  }
  if (c.decision_horizon > 0) {
    const auto table = series_level_confidence(series_level_key(c));
    if ((*table)[c.window_size] < c.confidence_level) {
      return error(ConfigErrorReason::kUndetectable,
                   "even " + std::to_string(c.window_size) + " exceedances out of " + std::to_string(c.window_size) +
                       " do not reach confidence_level over decision_horizon " + std::to_string(c.decision_horizon) +
                       " (series level " + std::to_string((*table)[c.window_size]) +
                       "); enlarge window_size, shorten the horizon or lower the level");
    }
  } else if (critical_exceedances(c.window_size, c.baseline_size, c.threshold_quantile, c.confidence_level) >
             c.window_size) {
    return error(ConfigErrorReason::kUndetectable,
                 "even " + std::to_string(c.window_size) + " exceedances out of " + std::to_string(c.window_size) +
                     " do not reach confidence_level; enlarge window_size or lower the level");
  }
  return std::nullopt;
}

std::optional<ConfigError> validate_particle_filter(const DetectorConfig& c) {
  if (c.particle_count < 10 || c.particle_count > 1000000) {
    return error(ConfigErrorReason::kParticleCount, "particle_count must be in [10, 1000000]");
  }
  if (!std::isfinite(c.max_fault_ratio) || c.max_fault_ratio <= 0.0 || c.max_fault_ratio > 1.0) {
    return error(ConfigErrorReason::kFaultRatio, "max_fault_ratio must be in (0, 1]");
  }
  if (!std::isfinite(c.onset_max_fault_ratio) || c.onset_max_fault_ratio <= 0.0 ||
      c.onset_max_fault_ratio > c.max_fault_ratio) {
    return error(ConfigErrorReason::kFaultRatio, "onset_max_fault_ratio must be in (0, max_fault_ratio]");
  }
  const CubicMap& m = c.map;
  if (!std::isfinite(m.a) || !std::isfinite(m.b) || !std::isfinite(m.c) || !std::isfinite(m.d)) {
    return error(ConfigErrorReason::kMap, "map coefficients must be finite");
  }
  if (!is_strictly_monotone(m, 1.0 - c.max_fault_ratio, 1.0)) {
    return error(ConfigErrorReason::kMap, "map must be strictly monotone over w_f in [1 - max_fault_ratio, 1]");
  }
  if (!std::isfinite(c.measurement_noise_scale) || c.measurement_noise_scale <= 0.0) {
    return error(ConfigErrorReason::kNoise, "measurement_noise_scale must be positive and finite");
  }
  if (!std::isfinite(c.student_t_dof) || c.student_t_dof <= 0.0) {
    return error(ConfigErrorReason::kNoise, "student_t_dof must be positive and finite");
  }
  if (!std::isfinite(c.process_noise_std) || c.process_noise_std < 0.0) {
    return error(ConfigErrorReason::kNoise, "process_noise_std must be >= 0 and finite");
  }
  if (!is_probability(c.p_healthy_to_fault) || !is_probability(c.p_fault_to_healthy)) {
    return error(ConfigErrorReason::kProbability, "transition probabilities must be in [0, 1]");
  }
  if (c.p_healthy_to_fault == 0.0) {
    return error(ConfigErrorReason::kProbability, "p_healthy_to_fault = 0 can never detect a fault");
  }
  return std::nullopt;
}

}  // namespace

SeriesLevelKey series_level_key(const DetectorConfig& c) {
  // A fixed Monte Carlo seed: the law is a property of (W, N, q, H, runs), not of a detector instance (the
  // detector's `seed` is the particle filter's and differs per actuator in some deployments).
  constexpr std::uint64_t kSeriesLevelSeed = 20170101;
  return SeriesLevelKey{c.window_size,  c.baseline_size,      c.decision_horizon,
                        c.horizon_runs, c.threshold_quantile, kSeriesLevelSeed};
}

std::optional<ConfigError> validate(const DetectorConfig& c) {
  if (c.baseline_size < 10 || c.baseline_size > 100000) {
    return error(ConfigErrorReason::kBaselineSize, "baseline_size must be in [10, 100000]");
  }
  if (!in_open_unit(c.confidence_level)) {
    return error(ConfigErrorReason::kConfidenceLevel, "confidence_level must be in (0, 1)");
  }
  return c.kind == DetectorKind::kDataDriven ? validate_data_driven(c) : validate_particle_filter(c);
}

nlohmann::json to_json(const DetectorConfig& c) {
  return {{"kind", to_string(c.kind)},
          {"baseline_size", c.baseline_size},
          {"confidence_level", c.confidence_level},
          {"window_size", c.window_size},
          {"threshold_quantile", c.threshold_quantile},
          {"tail", to_string(c.tail)},
          {"decision_horizon", c.decision_horizon},
          {"horizon_runs", c.horizon_runs},
          {"particle_count", c.particle_count},
          {"map", {{"a", c.map.a}, {"b", c.map.b}, {"c", c.map.c}, {"d", c.map.d}}},
          {"calibrate_from_baseline", c.calibrate_from_baseline},
          {"measurement_noise_scale", c.measurement_noise_scale},
          {"student_t_dof", c.student_t_dof},
          {"p_healthy_to_fault", c.p_healthy_to_fault},
          {"p_fault_to_healthy", c.p_fault_to_healthy},
          {"onset_max_fault_ratio", c.onset_max_fault_ratio},
          {"process_noise_std", c.process_noise_std},
          {"max_fault_ratio", c.max_fault_ratio},
          {"seed", c.seed}};
}

namespace {

// Reads j[key] into out when present; returns an error text on a wrong type.
std::optional<std::string> read(const nlohmann::json& j, const char* key, double& out) {
  if (!j.contains(key)) return std::nullopt;
  if (!j[key].is_number()) return std::string(key) + " must be a number";
  out = j[key].get<double>();
  return std::nullopt;
}
template <class U>
std::optional<std::string> read_unsigned(const nlohmann::json& j, const char* key, U& out) {
  if (!j.contains(key)) return std::nullopt;
  if (!j[key].is_number_unsigned()) return std::string(key) + " must be a non-negative integer";
  const auto v = j[key].get<std::uint64_t>();
  if (v > std::numeric_limits<U>::max()) return std::string(key) + " is too large";
  out = static_cast<U>(v);
  return std::nullopt;
}
std::optional<std::string> read(const nlohmann::json& j, const char* key, bool& out) {
  if (!j.contains(key)) return std::nullopt;
  if (!j[key].is_boolean()) return std::string(key) + " must be true or false";
  out = j[key].get<bool>();
  return std::nullopt;
}

}  // namespace

Result<DetectorConfig> detector_config_from_json(const nlohmann::json& j) {
  using R = Result<DetectorConfig>;
  if (!j.is_object()) return R::failure("detector configuration must be a JSON object");
  static const std::set<std::string> kKeys = {"kind",
                                              "baseline_size",
                                              "confidence_level",
                                              "window_size",
                                              "threshold_quantile",
                                              "tail",
                                              "decision_horizon",
                                              "horizon_runs",
                                              "particle_count",
                                              "map",
                                              "calibrate_from_baseline",
                                              "measurement_noise_scale",
                                              "student_t_dof",
                                              "p_healthy_to_fault",
                                              "p_fault_to_healthy",
                                              "onset_max_fault_ratio",
                                              "process_noise_std",
                                              "max_fault_ratio",
                                              "seed"};
  for (const auto& [key, value] : j.items()) {
    if (!kKeys.contains(key)) return R::failure("unknown detector configuration key '" + key + "'");
  }
  DetectorConfig c;
  if (j.contains("kind")) {
    const auto kind = j["kind"].is_string() ? parse_detector_kind(j["kind"].get<std::string>()) : std::nullopt;
    if (!kind) return R::failure("kind must be \"data\" or \"pf\"");
    c.kind = *kind;
  }
  if (j.contains("tail")) {
    const auto tail = j["tail"].is_string() ? parse_tail(j["tail"].get<std::string>()) : std::nullopt;
    if (!tail) return R::failure("tail must be \"upper\" or \"lower\"");
    c.tail = *tail;
  }
  std::optional<std::string> e;
  if ((e = read_unsigned(j, "baseline_size", c.baseline_size)) ||
      (e = read(j, "confidence_level", c.confidence_level)) || (e = read_unsigned(j, "window_size", c.window_size)) ||
      (e = read(j, "threshold_quantile", c.threshold_quantile)) ||
      (e = read_unsigned(j, "decision_horizon", c.decision_horizon)) ||
      (e = read_unsigned(j, "horizon_runs", c.horizon_runs)) ||
      (e = read_unsigned(j, "particle_count", c.particle_count)) ||
      (e = read(j, "calibrate_from_baseline", c.calibrate_from_baseline)) ||
      (e = read(j, "measurement_noise_scale", c.measurement_noise_scale)) ||
      (e = read(j, "student_t_dof", c.student_t_dof)) || (e = read(j, "p_healthy_to_fault", c.p_healthy_to_fault)) ||
      (e = read(j, "p_fault_to_healthy", c.p_fault_to_healthy)) ||
      (e = read(j, "onset_max_fault_ratio", c.onset_max_fault_ratio)) ||
      (e = read(j, "process_noise_std", c.process_noise_std)) || (e = read(j, "max_fault_ratio", c.max_fault_ratio)) ||
      (e = read_unsigned(j, "seed", c.seed))) {
    return R::failure(*e);
  }
  if (j.contains("map")) {
    const nlohmann::json& m = j["map"];
    if (!m.is_object()) return R::failure("map must be an object {a, b, c, d}");
    for (const auto& [key, value] : m.items()) {
      if (key != "a" && key != "b" && key != "c" && key != "d") {
        return R::failure("unknown map key '" + key + "'");
      }
    }
    if ((e = read(m, "a", c.map.a)) || (e = read(m, "b", c.map.b)) || (e = read(m, "c", c.map.c)) ||
        (e = read(m, "d", c.map.d))) {
      return R::failure("map: " + *e);
    }
  }
  if (auto invalid = validate(c)) return R::failure(invalid->message);
  return R::success(c);
}

}  // namespace phm::anomaly
