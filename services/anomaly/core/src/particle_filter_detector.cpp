// particle_filter_detector.cpp: §5.3 fault-mode particle filter (see the header for the model).
#include "phm/anomaly/particle_filter_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "json_state.hpp"

namespace phm::anomaly {

ParticleFilterDetector::ParticleFilterDetector(DetectorConfig config)
    : config_(std::move(config)), rng_(config_.seed), map_(config_.map), noise_scale_(config_.measurement_noise_scale) {
  if (!config_.calibrate_from_baseline) start_filter();
}

Result<ParticleFilterDetector> ParticleFilterDetector::create(const DetectorConfig& config) {
  using R = Result<ParticleFilterDetector>;
  if (config.kind != DetectorKind::kParticleFilter) return R::failure("configuration is not of kind \"pf\"");
  if (auto e = validate(config)) return R::failure(e->message);
  return R::success(ParticleFilterDetector(config));
}

double ParticleFilterDetector::uniform01() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double ParticleFilterDetector::standard_normal() {  // Box-Muller, one value per call, no cache
  const double u1 = 1.0 - uniform01();              // (0, 1]
  const double u2 = uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void ParticleFilterDetector::start_filter() {
  const double w = 1.0 / static_cast<double>(config_.particle_count);
  particles_.assign(config_.particle_count, Particle{Mode::kHealthy, 0.0, w});
  filtering_ = true;
}

void ParticleFilterDetector::resample() {  // systematic resampling, one uniform draw
  const std::size_t n = particles_.size();
  std::vector<Particle> out;
  out.reserve(n);
  const double step = 1.0 / static_cast<double>(n);
  const double u0 = uniform01() * step;
  double cumulative = particles_[0].weight;
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = u0 + static_cast<double>(k) * step;
    while (u > cumulative && i + 1 < n) cumulative += particles_[++i].weight;
    out.push_back(Particle{particles_[i].mode, particles_[i].fault_ratio, step});
  }
  particles_ = std::move(out);
}

double ParticleFilterDetector::fault_ratio_estimate() const {
  double mass = 0.0, sum = 0.0;
  for (const Particle& p : particles_) {
    if (p.mode == Mode::kTurnToTurn) {
      mass += p.weight;
      sum += p.weight * p.fault_ratio;
    }
  }
  return mass > 0.0 ? sum / mass : std::numeric_limits<double>::quiet_NaN();
}

AnomalyResult ParticleFilterDetector::observe(double feature, double flight_hours) {
  if (!std::isfinite(feature)) {
    AnomalyResult ignored = last_;
    ignored.sample_used = false;
    return ignored;
  }
  ++samples_used_;
  AnomalyResult r = last_;
  r.sample_used = true;
  if (!filtering_) {  // building the calibration baseline
    baseline_.push_back(feature);
    if (baseline_.size() == config_.baseline_size) {
      std::vector<double> s = baseline_;
      const auto mid = s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2);
      std::nth_element(s.begin(), mid, s.end());
      const double median = *mid;
      for (double& x : s) x = std::abs(x - median);
      std::nth_element(s.begin(), mid, s.end());
      const double sigma = 1.4826 * *mid;  // MAD -> standard deviation of a normal
      noise_scale_ = (std::isfinite(sigma) && sigma > 0.0) ? sigma : config_.measurement_noise_scale;
      map_.d += median - map_(1.0);  // the healthy level (w_f = 1) is this actuator's median
      start_filter();
      r.baseline_ready = true;
    }
    r.confidence = 0.0;
    last_ = r;
    return r;
  }
  r.baseline_ready = true;

  // Prediction (Eq. 18, f_b and f_t).
  const double max_wf = config_.max_fault_ratio;
  for (Particle& p : particles_) {
    const double u = uniform01();
    if (p.mode == Mode::kHealthy) {
      if (u < config_.p_healthy_to_fault) {
        p.mode = Mode::kTurnToTurn;
        p.fault_ratio = config_.onset_max_fault_ratio * uniform01();
      }
    } else if (u < config_.p_fault_to_healthy) {
      p.mode = Mode::kHealthy;
      p.fault_ratio = 0.0;
    } else {
      p.fault_ratio = std::clamp(p.fault_ratio + config_.process_noise_std * standard_normal(), 0.0, max_wf);
    }
  }

  // Update (Eq. 22) with the Student-t likelihood of the Eq. 19 prediction, in the log domain.
  const double nu = config_.student_t_dof;
  std::vector<double> log_w(particles_.size());
  double max_log_w = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    const double z = (feature - map_(1.0 - particles_[k].fault_ratio)) / noise_scale_;
    log_w[k] = std::log(particles_[k].weight) - 0.5 * (nu + 1.0) * std::log1p(z * z / nu);
    max_log_w = std::max(max_log_w, log_w[k]);
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    particles_[k].weight = std::isfinite(max_log_w) ? std::exp(log_w[k] - max_log_w) : 1.0;
    sum += particles_[k].weight;
  }
  double fault_mass = 0.0, sum_sq = 0.0;
  for (Particle& p : particles_) {
    p.weight /= sum;
    sum_sq += p.weight * p.weight;
    if (p.mode == Mode::kTurnToTurn) fault_mass += p.weight;
  }
  r.confidence = std::clamp(fault_mass, 0.0, 1.0);
  if (!r.detected && r.confidence >= config_.confidence_level) {
    r.detected = true;
    r.detection_flight_hours = flight_hours;
  }
  if (1.0 / sum_sq < 0.5 * static_cast<double>(particles_.size())) resample();
  last_ = r;
  return r;
}

std::string ParticleFilterDetector::serialize() const {
  std::ostringstream rng_text;
  rng_text << rng_;
  std::vector<int> modes;
  std::vector<double> ratios, weights;
  for (const Particle& p : particles_) {
    modes.push_back(static_cast<int>(p.mode));
    ratios.push_back(p.fault_ratio);
    weights.push_back(p.weight);
  }
  nlohmann::json j = detail::state_envelope(DetectorKind::kParticleFilter, config_, last_, samples_used_);
  j["rng"] = rng_text.str();
  j["baseline"] = baseline_;
  j["filtering"] = filtering_;
  j["map"] = {{"a", map_.a}, {"b", map_.b}, {"c", map_.c}, {"d", map_.d}};
  j["noise_scale"] = noise_scale_;
  j["particles"] = {{"mode", modes}, {"fault_ratio", ratios}, {"weight", weights}};
  return j.dump();
}

Result<ParticleFilterDetector> ParticleFilterDetector::deserialize(const std::string& json) {
  using R = Result<ParticleFilterDetector>;
  auto opened = detail::open_state(json, DetectorKind::kParticleFilter);
  if (!opened) return R::failure(opened.error);
  const nlohmann::json& j = opened.value->doc;
  try {
    ParticleFilterDetector d(opened.value->config);
    d.last_ = opened.value->last;
    d.samples_used_ = opened.value->samples_used;
    std::istringstream rng_text(j.at("rng").get<std::string>());
    rng_text >> d.rng_;
    if (rng_text.fail()) return R::failure("detector state: unreadable random-number generator state");
    d.baseline_ = j.at("baseline").get<std::vector<double>>();
    d.filtering_ = j.at("filtering").get<bool>();
    const nlohmann::json& m = j.at("map");
    d.map_ = CubicMap{m.at("a").get<double>(), m.at("b").get<double>(), m.at("c").get<double>(),
                      m.at("d").get<double>()};
    d.noise_scale_ = j.at("noise_scale").get<double>();
    const auto modes = j.at("particles").at("mode").get<std::vector<int>>();
    const auto ratios = j.at("particles").at("fault_ratio").get<std::vector<double>>();
    const auto weights = j.at("particles").at("weight").get<std::vector<double>>();
    const std::size_t n = d.config_.particle_count;
    const bool sizes_ok = d.filtering_ ? (modes.size() == n && ratios.size() == n && weights.size() == n)
                                       : (modes.empty() && ratios.empty() && weights.empty());
    if (!sizes_ok || d.baseline_.size() > d.config_.baseline_size || !detail::all_finite(d.baseline_) ||
        !detail::all_finite(ratios) || !detail::all_finite(weights) || !std::isfinite(d.noise_scale_) ||
        !(d.noise_scale_ > 0.0) || !std::isfinite(d.map_.a) || !std::isfinite(d.map_.b) || !std::isfinite(d.map_.c) ||
        !std::isfinite(d.map_.d)) {
      return R::failure("detector state is inconsistent with its configuration");
    }
    d.particles_.clear();
    for (std::size_t k = 0; k < modes.size(); ++k) {
      if (modes[k] != 0 && modes[k] != 1) return R::failure("detector state: unknown fault mode");
      if (!(weights[k] >= 0.0) || ratios[k] < 0.0 || ratios[k] > d.config_.max_fault_ratio) {
        return R::failure("detector state: particle out of range");
      }
      d.particles_.push_back(Particle{static_cast<Mode>(modes[k]), ratios[k], weights[k]});
    }
    return R::success(std::move(d));
  } catch (const nlohmann::json::exception& e) {
    return R::failure(std::string("detector state: ") + e.what());
  }
}

}  // namespace phm::anomaly
