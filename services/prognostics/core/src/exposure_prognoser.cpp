// exposure_prognoser.cpp: see exposure_prognoser.hpp.
#include "phm/prognostics/exposure_prognoser.hpp"

#include "f64_base64.hpp"
#include "hex_float.hpp"
#include "phm/prognostics/random.hpp"
#include "phm/prognostics/uncertainty.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace phm::prognostics {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite_pos(double v) { return std::isfinite(v) && v > 0.0; }

// Least-squares line y = a + b (e − e_ref) over the window.
struct LineFit {
  double a = 0.0, b = 0.0;
  double sxx = 0.0;  // Σ (e − ē)²
  double mean_e = 0.0;
  std::size_t n = 0;
  bool ok = false;
};
LineFit fit_line(const std::deque<double>& e, const std::deque<double>& y, double e_ref) {
  LineFit f;
  f.n = e.size();
  if (f.n < 2) return f;
  double me = 0.0, my = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    me += e[i] - e_ref;
    my += y[i];
  }
  me /= static_cast<double>(f.n);
  my /= static_cast<double>(f.n);
  double sxy = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    const double dx = e[i] - e_ref - me;
    f.sxx += dx * dx;
    sxy += dx * (y[i] - my);
  }
  f.mean_e = me;
  if (f.sxx > 0.0) {
    f.b = sxy / f.sxx;
    f.a = my - f.b * me;
    f.ok = true;
  } else {
    f.a = my;
  }
  return f;
}

}  // namespace

// ---- configuration ---------------------------------------------------------------------------------

std::optional<std::string> ExposureConfig::validate() const {
  if (!std::isfinite(law.alpha_per_c) || law.alpha_per_c < 0.0 || law.alpha_per_c > 1.0)
    return "exposure.alpha_per_c: must be in [0, 1] per °C";
  if (!std::isfinite(law.reference_temp_c) || std::abs(law.reference_temp_c) > 300.0)
    return "exposure.reference_temp_c: must be finite, within ±300 °C";
  if (law.substeps_per_segment < 1 || law.substeps_per_segment > 1000)
    return "exposure.substeps_per_segment: must be in [1, 1000]";
  if (!finite_pos(params.thermal.conductance_w_per_k)) return "exposure.thermal.conductance_w_per_k: must be > 0";
  if (!finite_pos(params.thermal.capacitance_j_per_k)) return "exposure.thermal.capacitance_j_per_k: must be > 0";
  if (!finite_pos(params.motor.phase_resistance_ohm)) return "exposure.thermal.phase_resistance_ohm: must be > 0";
  if (!std::isfinite(params.motor.resistance_temp_coeff_per_k) || params.motor.resistance_temp_coeff_per_k < 0.0)
    return "exposure.thermal.resistance_temp_coeff_per_k: must be >= 0";
  if (!finite_pos(params.screw.nominal_force_n)) return "exposure.thermal.nominal_force_n: must be > 0";
  // Full load must not run the winding away (Eq. 4: 3 I² R α < H).
  const double i = plant::phase_current_rms_for_load(params, 1.0);
  if (!(3.0 * i * i * params.motor.phase_resistance_ohm * params.motor.resistance_temp_coeff_per_k <
        params.thermal.conductance_w_per_k))
    return "exposure.thermal: thermal runaway at full load (3 I² R α ≥ H)";
  if (!std::isfinite(initial_winding_temp_c) || std::abs(initial_winding_temp_c) > 300.0)
    return "exposure.initial_winding_temp_c: must be finite, within ±300 °C";
  const sequencer::MissionProfile& c = climate;
  const double durations[] = {c.takeoff_h,        c.takeoff_spread_h, c.landing_h,
                              c.landing_spread_h, c.cruise_h,         c.cruise_spread_h};
  for (double d : durations)
    if (!std::isfinite(d) || d < 0.0 || d > 100.0)
      return "exposure.climate: durations and spreads must be in [0, 100] h";
  if (!(c.takeoff_h + c.cruise_h + c.landing_h > 0.0)) return "exposure.climate: a mission must last more than 0 h";
  const double loads[] = {c.takeoff_load,       c.takeoff_load_spread, c.cruise_load,
                          c.cruise_load_spread, c.landing_load,        c.landing_load_spread};
  for (double l : loads)
    if (!std::isfinite(l) || l < 0.0 || l > 1.0) return "exposure.climate: loads and spreads must be in [0, 1]";
  if (!std::isfinite(c.ground_min_c) || !std::isfinite(c.ground_max_c) || c.ground_min_c > c.ground_max_c ||
      c.ground_min_c < -100.0 || c.ground_max_c > 100.0)
    return "exposure.climate.ground_min_c/ground_max_c: need -100 <= min <= max <= 100 °C";
  if (!std::isfinite(c.cruise_c) || std::abs(c.cruise_c) > 100.0)
    return "exposure.climate.cruise_c: must be within ±100 °C";
  if (future_paths < 1 || future_paths > 100000) return "exposure.future_paths: must be in [1, 100000]";
  if (future_missions < 1 || future_missions > 100000) return "exposure.future_missions: must be in [1, 100000]";
  if (future_paths * future_missions > 4'000'000)
    return "exposure.future_paths × future_missions: at most 4e6 missions";
  if (window_size < 3 || window_size > 10000) return "exposure.window_size: must be in [3, 10000]";
  if (min_fit_points < 3 || min_fit_points > window_size) return "exposure.min_fit_points: must be in [3, window_size]";
  if (!finite_pos(min_noise_std)) return "exposure.min_noise_std: must be > 0";
  if (!std::isfinite(level_noise_per_sqrt_exposure) || level_noise_per_sqrt_exposure < 0.0)
    return "exposure.level_noise_per_sqrt_exposure: must be >= 0";
  if (!std::isfinite(rate_noise_per_sqrt_exposure) || rate_noise_per_sqrt_exposure < 0.0 ||
      rate_noise_per_sqrt_exposure > 10.0)
    return "exposure.rate_noise_per_sqrt_exposure: must be in [0, 10]";
  if (!finite_pos(default_noise_std)) return "exposure.default_noise_std: must be > 0";
  if (!std::isfinite(censor_below_fault_ratio) || censor_below_fault_ratio < 0.0 || censor_below_fault_ratio >= 1.0)
    return "exposure.censor_below_fault_ratio: must be in [0, 1) (0: the health map's first knot)";
  if (!finite_pos(rate_prior_median)) return "exposure.rate_prior_median: must be > 0";
  if (!finite_pos(rate_prior_log_sd) || rate_prior_log_sd > 10.0)
    return "exposure.rate_prior_log_sd: must be in (0, 10]";
  if (start_draws_per_particle < 1 || start_draws_per_particle > 1000)
    return "exposure.start_draws_per_particle: must be in [1, 1000]";
  if (!std::isfinite(kernel_discount) || kernel_discount < 0.5 || kernel_discount > 1.0)
    return "exposure.kernel_discount: must be in [0.5, 1]";
  return std::nullopt;
}

namespace {

struct KeyError {
  std::string message;
};

double number(const nlohmann::json& v, const std::string& key) {
  if (!v.is_number()) throw KeyError{key + ": must be a number"};
  return v.get<double>();
}
std::size_t count(const nlohmann::json& v, const std::string& key) {
  if (!v.is_number_integer() || v.get<std::int64_t>() < 0) throw KeyError{key + ": must be a non-negative integer"};
  return static_cast<std::size_t>(v.get<std::int64_t>());
}

void parse_climate(const nlohmann::json& j, sequencer::MissionProfile& c, const std::string& prefix) {
  if (!j.is_object()) throw KeyError{prefix + ": must be an object"};
  for (const auto& [key, v] : j.items()) {
    const std::string k = prefix + "." + key;
    if (key == "takeoff_h")
      c.takeoff_h = number(v, k);
    else if (key == "takeoff_spread_h")
      c.takeoff_spread_h = number(v, k);
    else if (key == "landing_h")
      c.landing_h = number(v, k);
    else if (key == "landing_spread_h")
      c.landing_spread_h = number(v, k);
    else if (key == "cruise_h")
      c.cruise_h = number(v, k);
    else if (key == "cruise_spread_h")
      c.cruise_spread_h = number(v, k);
    else if (key == "takeoff_load")
      c.takeoff_load = number(v, k);
    else if (key == "takeoff_load_spread")
      c.takeoff_load_spread = number(v, k);
    else if (key == "cruise_load")
      c.cruise_load = number(v, k);
    else if (key == "cruise_load_spread")
      c.cruise_load_spread = number(v, k);
    else if (key == "landing_load")
      c.landing_load = number(v, k);
    else if (key == "landing_load_spread")
      c.landing_load_spread = number(v, k);
    else if (key == "ground_min_c")
      c.ground_min_c = number(v, k);
    else if (key == "ground_max_c")
      c.ground_max_c = number(v, k);
    else if (key == "cruise_c")
      c.cruise_c = number(v, k);
    else if (key == "description") {
      if (!v.is_string()) throw KeyError{k + ": must be a string"};
    } else
      throw KeyError{k + ": unknown key"};
  }
}

nlohmann::json climate_to_json(const sequencer::MissionProfile& c) {
  return {{"takeoff_h", c.takeoff_h},       {"takeoff_spread_h", c.takeoff_spread_h},
          {"landing_h", c.landing_h},       {"landing_spread_h", c.landing_spread_h},
          {"cruise_h", c.cruise_h},         {"cruise_spread_h", c.cruise_spread_h},
          {"takeoff_load", c.takeoff_load}, {"takeoff_load_spread", c.takeoff_load_spread},
          {"cruise_load", c.cruise_load},   {"cruise_load_spread", c.cruise_load_spread},
          {"landing_load", c.landing_load}, {"landing_load_spread", c.landing_load_spread},
          {"ground_min_c", c.ground_min_c}, {"ground_max_c", c.ground_max_c},
          {"cruise_c", c.cruise_c}};
}

}  // namespace

util::Result<ExposureConfig> parse_exposure_config(const nlohmann::json& j) {
  util::Result<ExposureConfig> out;
  ExposureConfig c;
  try {
    if (!j.is_object()) throw KeyError{"exposure: must be an object"};
    for (const auto& [key, v] : j.items()) {
      const std::string k = "exposure." + key;
      if (key == "alpha_per_c")
        c.law.alpha_per_c = number(v, k);
      else if (key == "reference_temp_c")
        c.law.reference_temp_c = number(v, k);
      else if (key == "substeps_per_segment")
        c.law.substeps_per_segment = static_cast<int>(std::min<std::size_t>(count(v, k), 1u << 20));
      else if (key == "initial_winding_temp_c")
        c.initial_winding_temp_c = number(v, k);
      else if (key == "future_paths")
        c.future_paths = count(v, k);
      else if (key == "future_missions")
        c.future_missions = count(v, k);
      else if (key == "future_seed")
        c.future_seed = static_cast<std::uint64_t>(count(v, k));
      else if (key == "window_size")
        c.window_size = count(v, k);
      else if (key == "min_fit_points")
        c.min_fit_points = count(v, k);
      else if (key == "min_noise_std")
        c.min_noise_std = number(v, k);
      else if (key == "level_noise_per_sqrt_exposure")
        c.level_noise_per_sqrt_exposure = number(v, k);
      else if (key == "rate_noise_per_sqrt_exposure")
        c.rate_noise_per_sqrt_exposure = number(v, k);
      else if (key == "default_noise_std")
        c.default_noise_std = number(v, k);
      else if (key == "censor_below_fault_ratio")
        c.censor_below_fault_ratio = number(v, k);
      else if (key == "rate_prior_median")
        c.rate_prior_median = number(v, k);
      else if (key == "rate_prior_log_sd")
        c.rate_prior_log_sd = number(v, k);
      else if (key == "start_draws_per_particle")
        c.start_draws_per_particle = count(v, k);
      else if (key == "kernel_discount")
        c.kernel_discount = number(v, k);
      else if (key == "thermal") {
        if (!v.is_object()) throw KeyError{k + ": must be an object"};
        for (const auto& [tk, tv] : v.items()) {
          const std::string kk = k + "." + tk;
          if (tk == "conductance_w_per_k")
            c.params.thermal.conductance_w_per_k = number(tv, kk);
          else if (tk == "capacitance_j_per_k")
            c.params.thermal.capacitance_j_per_k = number(tv, kk);
          else if (tk == "phase_resistance_ohm")
            c.params.motor.phase_resistance_ohm = number(tv, kk);
          else if (tk == "resistance_temp_coeff_per_k")
            c.params.motor.resistance_temp_coeff_per_k = number(tv, kk);
          else if (tk == "nominal_force_n")
            c.params.screw.nominal_force_n = number(tv, kk);
          else
            throw KeyError{kk + ": unknown key"};
        }
      } else if (key == "climate") {
        parse_climate(v, c.climate, k);
      } else if (key == "climate_file") {
        if (!v.is_string()) throw KeyError{k + ": must be a file name"};
        std::ifstream f(v.get<std::string>());
        if (!f) throw KeyError{k + ": cannot read " + v.get<std::string>()};
        nlohmann::json cj;
        try {
          cj = nlohmann::json::parse(f);
        } catch (const nlohmann::json::exception& e) {
          throw KeyError{k + ": " + v.get<std::string>() + " is not JSON: " + e.what()};
        }
        parse_climate(cj, c.climate, "climate_file " + v.get<std::string>());
      } else {
        throw KeyError{k + ": unknown key"};
      }
    }
  } catch (const KeyError& e) {
    out.error = e.message;
    return out;
  }
  if (auto why = c.validate()) {
    out.error = *why;
    return out;
  }
  out.value = c;
  return out;
}

nlohmann::json exposure_config_to_json(const ExposureConfig& c) {
  return {{"alpha_per_c", c.law.alpha_per_c},
          {"reference_temp_c", c.law.reference_temp_c},
          {"substeps_per_segment", c.law.substeps_per_segment},
          {"initial_winding_temp_c", c.initial_winding_temp_c},
          {"thermal",
           {{"conductance_w_per_k", c.params.thermal.conductance_w_per_k},
            {"capacitance_j_per_k", c.params.thermal.capacitance_j_per_k},
            {"phase_resistance_ohm", c.params.motor.phase_resistance_ohm},
            {"resistance_temp_coeff_per_k", c.params.motor.resistance_temp_coeff_per_k},
            {"nominal_force_n", c.params.screw.nominal_force_n}}},
          {"climate", climate_to_json(c.climate)},
          {"future_paths", c.future_paths},
          {"future_missions", c.future_missions},
          {"future_seed", c.future_seed},
          {"window_size", c.window_size},
          {"min_fit_points", c.min_fit_points},
          {"min_noise_std", c.min_noise_std},
          {"level_noise_per_sqrt_exposure", c.level_noise_per_sqrt_exposure},
          {"rate_noise_per_sqrt_exposure", c.rate_noise_per_sqrt_exposure},
          {"default_noise_std", c.default_noise_std},
          {"censor_below_fault_ratio", c.censor_below_fault_ratio},
          {"rate_prior_median", c.rate_prior_median},
          {"rate_prior_log_sd", c.rate_prior_log_sd},
          {"start_draws_per_particle", c.start_draws_per_particle},
          {"kernel_discount", c.kernel_discount}};
}

std::optional<std::string> check_segments(std::span<const plant::ReportedSegment> segments) {
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (const char* why = plant::segment_problem(segments[i].flight()))
      return "segment " + std::to_string(i) + ": " + why;
  }
  return std::nullopt;
}

// ---- the futures -----------------------------------------------------------------------------------

FutureExposure::FutureExposure(const ExposureConfig& c) {
  const std::size_t k_paths = c.future_paths;
  hours_.resize(k_paths);
  exposure_.resize(k_paths);
  tail_rate_.resize(k_paths);
  double rate_sum = 0.0;
  for (std::size_t k = 0; k < k_paths; ++k) {
    sequencer::MissionPlanner planner(splitmix64(c.future_seed ^ splitmix64(k)), c.climate);
    plant::ExposureClock clock;
    clock.winding_temp_c = c.initial_winding_temp_c;
    std::vector<double>& h = hours_[k];
    std::vector<double>& e = exposure_[k];
    h.reserve(3 * c.future_missions + 1);
    e.reserve(3 * c.future_missions + 1);
    h.push_back(0.0);
    e.push_back(0.0);
    for (std::size_t m = 0; m < c.future_missions; ++m) {
      const sequencer::Mission mission = planner.next();
      for (const sequencer::Segment& s : mission.flight) {
        clock.apply(c.params, c.law,
                    plant::FlightSegment{s.duration_h, s.ambient_start_c, s.ambient_end_c, s.load_fraction});
        h.push_back(clock.operated_h);
        e.push_back(clock.exposure_h);
      }
    }
    tail_rate_[k] = e.back() / h.back();
    rate_sum += tail_rate_[k];
  }
  mean_rate_ = rate_sum / static_cast<double>(k_paths);
}

double FutureExposure::hours_to(std::size_t k, double exposure_h) const {
  const std::vector<double>& e = exposure_[k];
  const std::vector<double>& h = hours_[k];
  if (!(exposure_h > 0.0)) return 0.0;
  if (exposure_h >= e.back()) {
    return tail_rate_[k] > 0.0 ? h.back() + (exposure_h - e.back()) / tail_rate_[k]
                               : std::numeric_limits<double>::infinity();
  }
  const auto it = std::lower_bound(e.begin(), e.end(), exposure_h);
  const std::size_t j = static_cast<std::size_t>(it - e.begin());  // e[j-1] < exposure_h <= e[j], j >= 1
  const double de = e[j] - e[j - 1];
  const double x = de > 0.0 ? (exposure_h - e[j - 1]) / de : 1.0;
  return h[j - 1] + x * (h[j] - h[j - 1]);
}

// ---- the prognoser ---------------------------------------------------------------------------------

ExposurePrognoser::ExposurePrognoser(const PrognoserConfig& prognoser, const ExposureConfig& exposure,
                                     std::shared_ptr<const FutureExposure> future)
    : pc_(prognoser), ec_(exposure), future_(std::move(future)), rng_(prognoser.filter.seed) {
  log_eol_ = pc_.to_model(pc_.hazard.upper);
  if (ec_.censor_below_fault_ratio > 0.0) {
    log_censor_ = std::log(ec_.censor_below_fault_ratio);
  } else if (!pc_.health_map.empty()) {
    log_censor_ = std::log(pc_.health_map.fault_ratio.front());
  }
}

double ExposurePrognoser::log_likelihood(double y, double z) const {
  if (y < log_censor_) {
    // Censored: P(z + σ_y·N(0, 1) < y_c) = ½ erfc((z − y_c) / (σ_y √2)).
    const double p = 0.5 * std::erfc((z - log_censor_) / (sigma_y_ * std::sqrt(2.0)));
    return std::log(std::max(p, 1e-300));
  }
  const double nu = pc_.filter.student_t_dof;
  const double d = y - z;
  return -0.5 * (nu + 1.0) * std::log1p(d * d / (nu * sigma_y_ * sigma_y_));
}

double ExposurePrognoser::normal() {
  double u = 0.0, v = 0.0, s = 0.0;
  polar_pair(rng_, u, v, s);
  return u * polar_factor(s);
}

void ExposurePrognoser::normal_pair(double& a, double& b) {
  double u = 0.0, v = 0.0, s = 0.0;
  polar_pair(rng_, u, v, s);
  const double f = polar_factor(s);
  a = u * f;
  b = v * f;
}

void ExposurePrognoser::update_noise_scale() {
  // The robust scale (1.4826 · median |residual|) of the window's uncensored samples about their line.
  std::deque<double> e, y;
  for (std::size_t i = 0; i < win_e_.size(); ++i) {
    if (win_y_[i] >= log_censor_) {
      e.push_back(win_e_[i]);
      y.push_back(win_y_[i]);
    }
  }
  if (e.size() < 5) {
    sigma_y_ = std::max(ec_.min_noise_std, ec_.default_noise_std);
    return;
  }
  const LineFit f = fit_line(e, y, e.back());
  std::vector<double> res(e.size());
  for (std::size_t i = 0; i < res.size(); ++i) res[i] = std::abs(y[i] - (f.a + f.b * (e[i] - e.back())));
  const std::size_t mid = res.size() / 2;
  std::nth_element(res.begin(), res.begin() + static_cast<std::ptrdiff_t>(mid), res.end());
  double med = res[mid];
  if (res.size() % 2 == 0 && mid > 0) {
    const double lo = *std::max_element(res.begin(), res.begin() + static_cast<std::ptrdiff_t>(mid));
    med = 0.5 * (med + lo);
  }
  sigma_y_ = std::max(ec_.min_noise_std, 1.4826 * med);
}

void ExposurePrognoser::start() {
  // Adaptive importance sampling of (z_n, ln r) | window: the prior (z_n uniform on [ln 1e-5, ln W_f,EOL],
  // ln r ~ N(ln rate_prior_median, rate_prior_log_sd²)) times the window's likelihoods. Round 0 proposes
  // from the prior itself; each later round from a Gaussian fitted to the last round's weighted draws
  // (covariance doubled), its weights prior × likelihood / proposal.
  const int np = pc_.filter.particle_count;
  const std::size_t m = ec_.start_draws_per_particle * static_cast<std::size_t>(np);
  const double z_lo = std::log(1e-5), z_hi = log_eol_;
  const double mu_r = std::log(ec_.rate_prior_median), sd_r = ec_.rate_prior_log_sd;
  const double e_n = win_e_.back();
  auto log_prior = [&](double z, double lr) {
    if (z < z_lo || z > z_hi) return -std::numeric_limits<double>::infinity();
    const double u = (lr - mu_r) / sd_r;
    return -0.5 * u * u;
  };
  auto log_like = [&](double z, double lr) {
    const double r = std::exp(lr);
    double s = 0.0;
    for (std::size_t k = 0; k < win_e_.size(); ++k) s += log_likelihood(win_y_[k], z - r * (e_n - win_e_[k]));
    return s;
  };
  std::vector<double> dz(m), dl(m), lw(m);
  double mz = 0.0, ml = 0.0, czz = 0.0, czl = 0.0, cll = 0.0;  // the proposal of the round
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds; ++round) {
    double l11 = 0.0, l21 = 0.0, l22 = 0.0;
    if (round > 0) {
      l11 = std::sqrt(std::max(2.0 * czz, 1e-12));
      l21 = 2.0 * czl / l11;
      l22 = std::sqrt(std::max(2.0 * cll - l21 * l21, 1e-12));
    }
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < m; ++j) {
      double log_q = 0.0;
      if (round == 0) {
        dz[j] = z_lo + (z_hi - z_lo) * uniform01(rng_);
        dl[j] = mu_r + sd_r * normal();
        log_q = log_prior(dz[j], dl[j]);
      } else {
        double x1 = 0.0, x2 = 0.0;
        normal_pair(x1, x2);
        dz[j] = mz + l11 * x1;
        dl[j] = ml + l21 * x1 + l22 * x2;
        log_q = -0.5 * (x1 * x1 + x2 * x2);  // up to the constant log |L|, the same for every draw
      }
      const double lp = log_prior(dz[j], dl[j]);
      lw[j] = std::isfinite(lp) ? lp + log_like(dz[j], dl[j]) - log_q : -std::numeric_limits<double>::infinity();
      best = std::max(best, lw[j]);
    }
    double sum = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      lw[j] = std::isfinite(lw[j]) ? std::exp(lw[j] - best) : 0.0;
      sum += lw[j];
    }
    mz = ml = czz = czl = cll = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      lw[j] /= sum;
      mz += lw[j] * dz[j];
      ml += lw[j] * dl[j];
    }
    for (std::size_t j = 0; j < m; ++j) {
      const double a = dz[j] - mz, b = dl[j] - ml;
      czz += lw[j] * a * a;
      czl += lw[j] * a * b;
      cll += lw[j] * b * b;
    }
  }
  // N particles from the last round's weighted draws (systematic resampling).
  z_.resize(np);
  r_.resize(np);
  const double u = uniform01(rng_) / np;
  double cum = lw[0];
  std::size_t src = 0;
  for (int i = 0; i < np; ++i) {
    const double target = u + static_cast<double>(i) / np;
    while (cum < target && src < m - 1) cum += lw[++src];
    z_(i) = dz[src];
    r_(i) = std::exp(dl[src]);
  }
  w_.setConstant(np, 1.0 / np);
  liu_west_kernel();
  active_ = true;
}

void ExposurePrognoser::liu_west_kernel() {
  const double delta = ec_.kernel_discount;
  if (delta >= 1.0) return;
  const int np = pc_.filter.particle_count;
  const double a = (3.0 * delta - 1.0) / (2.0 * delta), h2 = 1.0 - a * a;
  Eigen::ArrayXd lr = r_.log();
  const double mz = (z_ * w_).sum(), ml = (lr * w_).sum();
  const double czz = ((z_ - mz).square() * w_).sum(), cll = ((lr - ml).square() * w_).sum();
  const double czl = ((z_ - mz) * (lr - ml) * w_).sum();
  const double l11 = std::sqrt(std::max(h2 * czz, 0.0));
  const double l21 = l11 > 0.0 ? h2 * czl / l11 : 0.0;
  const double l22 = std::sqrt(std::max(h2 * cll - l21 * l21, 0.0));
  for (int i = 0; i < np; ++i) {
    double x1 = 0.0, x2 = 0.0;
    normal_pair(x1, x2);
    z_(i) = a * z_(i) + (1.0 - a) * mz + l11 * x1;
    r_(i) = std::exp(a * lr(i) + (1.0 - a) * ml + l21 * x1 + l22 * x2);
  }
}

void ExposurePrognoser::step(double d_exposure, double y) {
  const int np = pc_.filter.particle_count;
  if (d_exposure > 0.0) {
    const double sq = std::sqrt(d_exposure);
    const double sz = ec_.level_noise_per_sqrt_exposure * sq;
    const double sr = ec_.rate_noise_per_sqrt_exposure * sq;
    for (int i = 0; i < np; ++i) {
      z_(i) += r_(i) * d_exposure;
      if (sz > 0.0 && sr > 0.0) {
        double a = 0.0, b = 0.0;
        normal_pair(a, b);
        z_(i) += sz * a;
        r_(i) *= std::exp(sr * b);
      } else if (sz > 0.0) {
        z_(i) += sz * normal();
      }
    }
    if (sz <= 0.0 && sr > 0.0) {
      // The rate's random walk alone: both variates of each polar pair, two particles at a time.
      for (int i = 0; i < np; i += 2) {
        double a = 0.0, b = 0.0;
        normal_pair(a, b);
        r_(i) *= std::exp(sr * a);
        if (i + 1 < np) r_(i + 1) *= std::exp(sr * b);
      }
    }
  }
  // Student-t likelihood (Eq. 22), or the censored one below y_c, in the log domain relative to the best.
  Eigen::ArrayXd logw(np);
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < np; ++i) {
    logw(i) = std::log(w_(i)) + log_likelihood(y, z_(i));
    best = std::max(best, logw(i));
  }
  double sum = 0.0;
  for (int i = 0; i < np; ++i) {
    w_(i) = std::exp(logw(i) - best);
    sum += w_(i);
  }
  w_ /= sum;
  const double ess = effective_sample_size(w_);
  if (ess < pc_.filter.ess_resample_fraction * np) {
    // Systematic resampling.
    const double u = uniform01(rng_) / np;
    Eigen::ArrayXd z2(np), r2(np);
    double cum = w_(0);
    int src = 0;
    for (int j = 0; j < np; ++j) {
      const double target = u + static_cast<double>(j) / np;
      while (cum < target && src < np - 1) cum += w_(++src);
      z2(j) = z_(src);
      r2(j) = r_(src);
    }
    z_ = z2;
    r_ = r2;
    w_.setConstant(1.0 / np);
    liu_west_kernel();
  }
}

void ExposurePrognoser::start_if_ready() {
  if (!active_ && win_e_.size() >= ec_.min_fit_points) start();
}

StepResult ExposurePrognoser::observe(double flight_hours, double exposure_h, double feature, bool may_start) {
  StepResult out;
  out.filter_active = active_;
  if (!std::isfinite(flight_hours)) {
    out.reason = RejectReason::kNonFiniteTime;
  } else if (std::abs(flight_hours) > Prognoser::kMaxFlightHours) {
    out.reason = RejectReason::kTimeOutOfRange;
  } else if (!std::isfinite(feature)) {
    out.reason = RejectReason::kNonFiniteFeature;
  } else if (!std::isfinite(exposure_h) || exposure_h < 0.0 || (has_last_ && exposure_h < last_e_)) {
    out.reason = RejectReason::kBadExposure;
  } else if (has_last_ && flight_hours < last_t_) {
    out.reason = RejectReason::kTimeWentBackwards;
  } else if (has_last_ && flight_hours == last_t_ && pc_.repeated_time == RepeatedTimePolicy::kReject) {
    out.reason = RejectReason::kRepeatedTime;
  }
  if (out.reason != RejectReason::kNone) return out;

  const double y = pc_.to_model(feature);
  if (active_) step(exposure_h - last_e_, y);
  win_e_.push_back(exposure_h);
  win_y_.push_back(y);
  while (win_e_.size() > ec_.window_size) {
    win_e_.pop_front();
    win_y_.pop_front();
  }
  update_noise_scale();
  ++accepted_;
  last_t_ = flight_hours;
  last_e_ = exposure_h;
  has_last_ = true;
  if (may_start) start_if_ready();
  out.accepted = true;
  out.filter_active = active_;
  if (active_) {
    out.feature_estimate = pc_.from_model((z_ * w_).sum());
    out.effective_sample_size = effective_sample_size(w_);
  }
  return out;
}

ExposureEstimate ExposurePrognoser::exposure_estimate() const {
  ExposureEstimate e;
  e.exposure_h = last_e_;
  if (active_) {
    e.log_fault_ratio = (z_ * w_).sum();
    e.rate_per_exposure_h = (r_ * w_).sum();
  } else {
    e.log_fault_ratio = kNaN;
    e.rate_per_exposure_h = kNaN;
  }
  return e;
}

RulEstimate ExposurePrognoser::predict() const {
  RulEstimate est;
  est.prediction_time_h = last_t_;
  est.threshold = pc_.hazard.upper;
  est.hazard_lower = pc_.hazard.lower;
  est.noise_std = sigma_y_;
  est.a = est.b = est.c = est.d = 0.0;  // Eq. 24 is not this model's (ExposureEstimate has its state)
  est.origin_h = 0.0;
  const ExposureEstimate xe = exposure_estimate();
  est.exposure_h = xe.exposure_h;
  est.log_fault_ratio = xe.log_fault_ratio;
  est.rate_per_exposure_h = xe.rate_per_exposure_h;
  if (!active_ || !future_) {
    est.status = RulStatus::kTooFewPoints;
    return est;
  }
  const int np = pc_.filter.particle_count;
  const std::size_t k_paths = future_->paths();
  const std::size_t offset = static_cast<std::size_t>(splitmix64(pc_.filter.seed ^ splitmix64(accepted_)) % k_paths);
  const double horizon = pc_.prediction.horizon_h;
  Eigen::ArrayXd t_fail(np);
  double failed_now = 0.0;
  for (int i = 0; i < np; ++i) {
    if (z_(i) >= log_eol_) {
      t_fail(i) = 0.0;
      failed_now += w_(i);
      continue;
    }
    const double need = (log_eol_ - z_(i)) / r_(i);
    const double h = future_->hours_to((static_cast<std::size_t>(i) + offset) % k_paths, need);
    t_fail(i) = std::min(h, horizon);
  }
  const Percentiles p = WeightedSamplesView{t_fail, w_}.percentiles();
  est.rul_p05_h = p.p05;
  est.rul_p50_h = p.p50;
  est.rul_p95_h = p.p95;
  est.eol_p50_h = last_t_ + p.p50;
  est.feature_estimate = pc_.from_model((z_ * w_).sum());
  est.failure_probability_now = failed_now;
  est.status = p.p95 >= horizon ? RulStatus::kHorizonExceeded : RulStatus::kOk;
  est.valid = est.status == RulStatus::kOk;
  return est;
}

// ---- persistence -----------------------------------------------------------------------------------

std::string ExposurePrognoser::serialize() const {
  std::vector<double> we(win_e_.begin(), win_e_.end()), wy(win_y_.begin(), win_y_.end());
  std::ostringstream rng;
  rng << rng_;
  nlohmann::json j = {{"format", kFormat},
                      {"accepted", accepted_},
                      {"last_t", detail::hex(last_t_)},
                      {"last_e", detail::hex(last_e_)},
                      {"has_last", has_last_},
                      {"active", active_},
                      {"sigma_y", detail::hex(sigma_y_)},
                      {"window_e", detail::encode_f64(we.data(), we.size())},
                      {"window_y", detail::encode_f64(wy.data(), wy.size())},
                      {"z", detail::encode_f64(z_.data(), static_cast<std::size_t>(z_.size()))},
                      {"r", detail::encode_f64(r_.data(), static_cast<std::size_t>(r_.size()))},
                      {"w", detail::encode_f64(w_.data(), static_cast<std::size_t>(w_.size()))},
                      {"rng", rng.str()}};
  return j.dump();
}

util::Result<ExposurePrognoser> ExposurePrognoser::deserialize(const PrognoserConfig& prognoser,
                                                               const ExposureConfig& exposure,
                                                               std::shared_ptr<const FutureExposure> future,
                                                               const std::string& text) {
  auto fail = [](const std::string& why) {
    return util::Result<ExposurePrognoser>::failure("exposure prognoser: " + why);
  };
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.at("format").get<std::string>() != kFormat) return fail("format is not " + std::string(kFormat));
    ExposurePrognoser p(prognoser, exposure, std::move(future));
    p.accepted_ = j.at("accepted").get<std::size_t>();
    p.last_t_ = detail::unhex(j.at("last_t"));
    p.last_e_ = detail::unhex(j.at("last_e"));
    p.has_last_ = j.at("has_last").get<bool>();
    p.active_ = j.at("active").get<bool>();
    p.sigma_y_ = detail::unhex(j.at("sigma_y"));
    auto we = detail::decode_f64(j.at("window_e").get<std::string>());
    auto wy = detail::decode_f64(j.at("window_y").get<std::string>());
    auto z = detail::decode_f64(j.at("z").get<std::string>());
    auto r = detail::decode_f64(j.at("r").get<std::string>());
    auto w = detail::decode_f64(j.at("w").get<std::string>());
    if (!we || !wy || !z || !r || !w) return fail("an array is not base64 of binary64 values");
    if (we->size() != wy->size() || we->size() > exposure.window_size) return fail("window sizes");
    for (std::size_t i = 0; i < we->size(); ++i) {
      if (!std::isfinite((*we)[i]) || !std::isfinite((*wy)[i]) || (i > 0 && (*we)[i] < (*we)[i - 1]))
        return fail("window values not finite or exposure decreasing");
    }
    p.win_e_.assign(we->begin(), we->end());
    p.win_y_.assign(wy->begin(), wy->end());
    const std::size_t np = static_cast<std::size_t>(prognoser.filter.particle_count);
    if (p.active_) {
      if (z->size() != np || r->size() != np || w->size() != np)
        return fail("particle count is not the configuration's");
      double sum = 0.0;
      for (std::size_t i = 0; i < np; ++i) {
        if (!std::isfinite((*z)[i]) || !((*r)[i] > 0.0) || !std::isfinite((*r)[i]) || !((*w)[i] >= 0.0))
          return fail("a particle is not finite, or its rate or weight not positive");
        sum += (*w)[i];
      }
      if (!(std::abs(sum - 1.0) < 1e-6)) return fail("weights do not sum to 1");
      p.z_ = Eigen::Map<const Eigen::ArrayXd>(z->data(), static_cast<Eigen::Index>(np));
      p.r_ = Eigen::Map<const Eigen::ArrayXd>(r->data(), static_cast<Eigen::Index>(np));
      p.w_ = Eigen::Map<const Eigen::ArrayXd>(w->data(), static_cast<Eigen::Index>(np));
    } else if (!z->empty()) {
      return fail("particles before the start");
    }
    if (!std::isfinite(p.last_t_) || !std::isfinite(p.last_e_) || !std::isfinite(p.sigma_y_))
      return fail("non-finite scalars");
    std::istringstream rng(j.at("rng").get<std::string>());
    rng >> p.rng_;
    if (rng.fail()) return fail("unreadable generator state");
    return p;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

}  // namespace phm::prognostics
