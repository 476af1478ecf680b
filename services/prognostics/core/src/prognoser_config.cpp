// Parsing and validation of PrognoserConfig.
#include "phm/prognostics/prognoser_config.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

namespace phm::prognostics {

namespace {
// Linear interpolation of ln y against ln x through the knots (xs, ys strictly increasing and > 0),
// extrapolated with the end segments. No allocation: the knots are logged where they are compared.
double log_log_interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double log_x) {
  std::size_t k = 1;
  while (k + 1 < xs.size() && log_x > std::log(xs[k])) ++k;
  const double x0 = std::log(xs[k - 1]), x1 = std::log(xs[k]);
  const double y0 = std::log(ys[k - 1]), y1 = std::log(ys[k]);
  return y0 + (log_x - x0) / (x1 - x0) * (y1 - y0);
}
}  // namespace

double HealthMap::log_fault_ratio(double feature_value) const {
  return log_log_interpolate(feature, fault_ratio, std::log(feature_value));
}

double HealthMap::feature_at_log(double log_fault_ratio) const {
  return std::exp(log_log_interpolate(fault_ratio, feature, log_fault_ratio));
}

std::optional<std::string> PrognoserConfig::validate() const {
  std::ostringstream err;
  const auto bad = [&err](const char* key, const char* why) { err << key << ": " << why << "; "; };
  const auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (window_size < 5) bad("window_size", "must be >= 5 (4 parameters)");
  if (min_fit_points < 5 || min_fit_points > window_size) bad("min_fit_points", "must be in [5, window_size]");
  if (!finite_pos(min_noise_std)) bad("min_noise_std", "must be finite and > 0");
  if (!finite_pos(fit.time_scale_h)) bad("time_scale_h", "must be finite and > 0");
  if (!finite_pos(fit.max_exp_rate_per_h)) bad("max_exp_rate_per_h", "must be finite and > 0");
  if (!finite_pos(fit.min_exp_rate_per_h) || !(fit.min_exp_rate_per_h < fit.max_exp_rate_per_h))
    bad("min_exp_rate_per_h", "must be finite, > 0 and < max_exp_rate_per_h");
  if (!(std::isfinite(fit.ridge) && fit.ridge >= 0.0)) bad("ridge", "must be finite and >= 0");
  if (fit.lm_iterations < 0 || fit.lm_iterations > 50) bad("lm_iterations", "must be in [0, 50]");
  if (fit.grid_points < 2 || fit.grid_points > 1000) bad("grid_points", "must be in [2, 1000]");
  if (fit.grid_search_every < 0) bad("grid_search_every", "must be >= 0");
  if (filter.particle_count < 10 || filter.particle_count > 1000000) bad("particle_count", "must be in [10, 1e6]");
  if (!(filter.ess_resample_fraction >= 0.0 && filter.ess_resample_fraction <= 1.0))
    bad("ess_resample_fraction", "must be in [0, 1]");
  if (!finite_pos(filter.student_t_dof)) bad("student_t_dof", "must be finite and > 0");
  if (!(std::isfinite(filter.level_noise_ratio) && filter.level_noise_ratio >= 0.0))
    bad("level_noise_ratio", "must be finite and >= 0");
  if (!(std::isfinite(filter.increment_noise_ratio) && filter.increment_noise_ratio >= 0.0 &&
        filter.increment_noise_ratio <= 100.0))
    bad("increment_noise_ratio", "must be finite, >= 0 and <= 100");
  if (!(std::isfinite(filter.rate_noise_per_sqrt_h) && filter.rate_noise_per_sqrt_h >= 0.0))
    bad("rate_noise_per_sqrt_h", "must be finite and >= 0");
  if (!(std::isfinite(filter.initial_rate_spread) && filter.initial_rate_spread >= 0.0))
    bad("initial_rate_spread", "must be finite and >= 0");
  if (!std::isfinite(hazard.lower) || !std::isfinite(hazard.upper) || hazard.upper < hazard.lower)
    bad("hazard_lower/hazard_upper", "must be finite with hazard_lower <= hazard_upper");
  if (!finite_pos(log_floor)) bad("log_floor", "must be finite and > 0");
  if (!health_map.empty()) {
    bool ok = health_map.feature.size() >= 2 && health_map.feature.size() == health_map.fault_ratio.size();
    for (std::size_t i = 0; ok && i < health_map.feature.size(); ++i) {
      ok = finite_pos(health_map.feature[i]) && finite_pos(health_map.fault_ratio[i]) &&
           (i == 0 || (health_map.feature[i] > health_map.feature[i - 1] &&
                       health_map.fault_ratio[i] > health_map.fault_ratio[i - 1]));
    }
    if (!ok)
      bad("health_map", "needs >= 2 knots, feature and fault_ratio of equal size, finite, > 0, strictly increasing");
    if (scale != FeatureScale::kLog) bad("health_map", "needs feature_scale \"log\"");
  }
  if (scale == FeatureScale::kLog && !(hazard.lower > log_floor))
    bad("hazard_lower", "must be > log_floor with feature_scale \"log\"");
  if (!finite_pos(prediction.step_h)) bad("prediction_step_h", "must be finite and > 0");
  if (!finite_pos(prediction.resolution_h) || prediction.resolution_h > prediction.step_h)
    bad("prediction_resolution_h", "must be finite, > 0 and <= prediction_step_h");
  if (!finite_pos(prediction.horizon_h) || prediction.horizon_h < prediction.step_h ||
      prediction.horizon_h / prediction.step_h > 1e7)
    bad("prediction_horizon_h", "must be >= prediction_step_h and at most 1e7 steps");
  const std::string s = err.str();
  if (s.empty()) return std::nullopt;
  return s.substr(0, s.size() - 2);
}

nlohmann::json prognoser_config_to_json(const PrognoserConfig& c) {
  return nlohmann::json{{"repeated_time",
                         c.repeated_time == RepeatedTimePolicy::kReject ? "reject" : "measurement_update"},
                        {"feature_scale", c.scale == FeatureScale::kLog ? "log" : "linear"},
                        {"log_floor", c.log_floor},
                        {"health_map", {{"feature", c.health_map.feature}, {"fault_ratio", c.health_map.fault_ratio}}},
                        {"window_size", c.window_size},
                        {"min_fit_points", c.min_fit_points},
                        {"min_noise_std", c.min_noise_std},
                        {"time_scale_h", c.fit.time_scale_h},
                        {"max_exp_rate_per_h", c.fit.max_exp_rate_per_h},
                        {"min_exp_rate_per_h", c.fit.min_exp_rate_per_h},
                        {"ridge", c.fit.ridge},
                        {"lm_iterations", c.fit.lm_iterations},
                        {"grid_points", c.fit.grid_points},
                        {"grid_search_every", c.fit.grid_search_every},
                        {"particle_count", c.filter.particle_count},
                        {"ess_resample_fraction", c.filter.ess_resample_fraction},
                        {"student_t_dof", c.filter.student_t_dof},
                        {"level_noise_ratio", c.filter.level_noise_ratio},
                        {"increment_noise_ratio", c.filter.increment_noise_ratio},
                        {"rate_noise_per_sqrt_h", c.filter.rate_noise_per_sqrt_h},
                        {"initial_rate_spread", c.filter.initial_rate_spread},
                        {"seed", c.filter.seed},
                        {"hazard_lower", c.hazard.lower},
                        {"hazard_upper", c.hazard.upper},
                        {"prediction_step_h", c.prediction.step_h},
                        {"prediction_resolution_h", c.prediction.resolution_h},
                        {"prediction_horizon_h", c.prediction.horizon_h}};
}

util::Result<PrognoserConfig> parse_prognoser_config(const nlohmann::json& j) {
  util::Result<PrognoserConfig> out;
  if (!j.is_object()) {
    out.error = "prognoser config must be a JSON object";
    return out;
  }
  PrognoserConfig c;
  try {
    for (const auto& item : j.items()) {
      // Named references, not a structured binding: clang before 16 cannot capture one in the lambdas.
      const std::string& key = item.key();
      const nlohmann::json& v = item.value();
      const auto need_number = [&]() {
        if (!v.is_number()) throw std::invalid_argument(key + ": must be a number");
      };
      const auto need_unsigned = [&]() {
        if (!v.is_number_unsigned()) throw std::invalid_argument(key + ": must be a non-negative integer");
      };
      const auto need_integer = [&]() {
        if (!v.is_number_integer()) throw std::invalid_argument(key + ": must be an integer");
      };
      if (key == "repeated_time") {
        if (v == "reject")
          c.repeated_time = RepeatedTimePolicy::kReject;
        else if (v == "measurement_update")
          c.repeated_time = RepeatedTimePolicy::kMeasurementUpdate;
        else
          throw std::invalid_argument(key + ": must be \"measurement_update\" or \"reject\"");
      } else if (key == "feature_scale") {
        if (v == "log")
          c.scale = FeatureScale::kLog;
        else if (v == "linear")
          c.scale = FeatureScale::kLinear;
        else
          throw std::invalid_argument(key + ": must be \"linear\" or \"log\"");
      } else if (key == "log_floor") {
        need_number();
        c.log_floor = v.get<double>();
      } else if (key == "health_map") {
        if (!v.is_object() || !v.contains("feature") || !v.contains("fault_ratio") || v.size() != 2 ||
            !v.at("feature").is_array() || !v.at("fault_ratio").is_array())
          throw std::invalid_argument(key + ": must be {\"feature\": [...], \"fault_ratio\": [...]}");
        for (const auto* name : {"feature", "fault_ratio"}) {
          for (const auto& x : v.at(name)) {
            if (!x.is_number()) throw std::invalid_argument(key + "." + name + ": must hold numbers");
          }
        }
        c.health_map.feature = v.at("feature").get<std::vector<double>>();
        c.health_map.fault_ratio = v.at("fault_ratio").get<std::vector<double>>();
      } else if (key == "window_size") {
        need_unsigned();
        c.window_size = v.get<std::size_t>();
      } else if (key == "min_fit_points") {
        need_unsigned();
        c.min_fit_points = v.get<std::size_t>();
      } else if (key == "min_noise_std") {
        need_number();
        c.min_noise_std = v.get<double>();
      } else if (key == "time_scale_h") {
        need_number();
        c.fit.time_scale_h = v.get<double>();
      } else if (key == "max_exp_rate_per_h") {
        need_number();
        c.fit.max_exp_rate_per_h = v.get<double>();
      } else if (key == "min_exp_rate_per_h") {
        need_number();
        c.fit.min_exp_rate_per_h = v.get<double>();
      } else if (key == "ridge") {
        need_number();
        c.fit.ridge = v.get<double>();
      } else if (key == "lm_iterations") {
        need_integer();
        c.fit.lm_iterations = v.get<int>();
      } else if (key == "grid_points") {
        need_integer();
        c.fit.grid_points = v.get<int>();
      } else if (key == "grid_search_every") {
        need_integer();
        c.fit.grid_search_every = v.get<int>();
      } else if (key == "particle_count") {
        need_integer();
        c.filter.particle_count = v.get<int>();
      } else if (key == "ess_resample_fraction") {
        need_number();
        c.filter.ess_resample_fraction = v.get<double>();
      } else if (key == "student_t_dof") {
        need_number();
        c.filter.student_t_dof = v.get<double>();
      } else if (key == "level_noise_ratio") {
        need_number();
        c.filter.level_noise_ratio = v.get<double>();
      } else if (key == "increment_noise_ratio") {
        need_number();
        c.filter.increment_noise_ratio = v.get<double>();
      } else if (key == "rate_noise_per_sqrt_h") {
        need_number();
        c.filter.rate_noise_per_sqrt_h = v.get<double>();
      } else if (key == "initial_rate_spread") {
        need_number();
        c.filter.initial_rate_spread = v.get<double>();
      } else if (key == "seed") {
        need_unsigned();
        c.filter.seed = v.get<std::uint64_t>();
      } else if (key == "failure_threshold") {
        need_number();
        c.with_threshold(v.get<double>());
      } else if (key == "hazard_lower") {
        need_number();
        c.hazard.lower = v.get<double>();
      } else if (key == "hazard_upper") {
        need_number();
        c.hazard.upper = v.get<double>();
      } else if (key == "prediction_step_h") {
        need_number();
        c.prediction.step_h = v.get<double>();
      } else if (key == "prediction_resolution_h") {
        need_number();
        c.prediction.resolution_h = v.get<double>();
      } else if (key == "prediction_horizon_h") {
        need_number();
        c.prediction.horizon_h = v.get<double>();
      } else
        throw std::invalid_argument(key + ": unknown key");
    }
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  if (j.contains("failure_threshold") && (j.contains("hazard_lower") || j.contains("hazard_upper"))) {
    out.error = "failure_threshold: give either failure_threshold or hazard_lower/hazard_upper";
    return out;
  }
  if (std::optional<std::string> why = c.validate()) {
    out.error = *why;
    return out;
  }
  out.value = c;
  return out;
}

}  // namespace phm::prognostics
