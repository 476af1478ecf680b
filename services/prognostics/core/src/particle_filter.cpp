// SIR particle filter (paper Eq. 20–22); model and noise choices are documented in particle_filter.hpp.
#include "phm/prognostics/particle_filter.hpp"

#include "variate_stream.hpp"

#include <cassert>
#include <cmath>
#include <sstream>

namespace phm::prognostics {

ParticleFilter::ParticleFilter(const ParticleFilterOptions& options)
    : options_(options),
      rng_(options.seed),
      level_(Eigen::ArrayXd::Zero(options.particle_count)),
      rate_(Eigen::ArrayXd::Ones(options.particle_count)),
      weight_(Eigen::ArrayXd::Constant(options.particle_count, 1.0 / options.particle_count)),
      noise_(options.particle_count),
      normal_batch_(options.particle_count),
      lik_(options.particle_count),
      level_tmp_(options.particle_count),
      rate_tmp_(options.particle_count) {
  assert(options.particle_count > 0);
}

void ParticleFilter::initialize(double level, double level_std) {
  EngineVariates source{rng_};
  initialize_from(source, level, level_std);
}

FilterStepStats ParticleFilter::step(double model_increment, double dt_h, double y, double noise_std) {
  EngineVariates source{rng_};
  return step_from(source, model_increment, dt_h, y, noise_std);
}

template <class Source>
void ParticleFilter::initialize_from(Source& source, double level, double level_std) {
  normal_batch_.fill_from(source, noise_);
  level_ = level + level_std * noise_;
  normal_batch_.fill_from(source, noise_);
  rate_ = (options_.initial_rate_spread * noise_).exp();
  weight_.setConstant(1.0 / static_cast<double>(weight_.size()));
}

template <class Source>
FilterStepStats ParticleFilter::step_from(Source& source, double model_increment, double dt_h, double y,
                                          double noise_std) {
  // dt_h == 0: a second measurement at the same time; the prediction below leaves the particles
  // where they are (zero increment, zero process noise) and only the weights are updated.
  assert(noise_std > 0.0 && dt_h >= 0.0);
  const double sqrt_dt = std::sqrt(dt_h);
  // Prediction (Eq. 20): the tuned Eq. 24 increment scaled per particle, plus process noise.
  normal_batch_.fill_from(source, noise_);
  const double sigma_x = options_.level_noise_ratio * noise_std * sqrt_dt;
  if (options_.increment_noise_ratio > 0.0 && dt_h > 0.0) {
    // s_i² = σ_x² Δt + κ² (β_i Δf)² / Δt (particle_filter.hpp)
    const double k = options_.increment_noise_ratio * model_increment / sqrt_dt;
    level_ += rate_ * model_increment + (sigma_x * sigma_x + (k * rate_).square()).sqrt() * noise_;
  } else {
    level_ += rate_ * model_increment + sigma_x * noise_;
  }
  normal_batch_.fill_from(source, noise_);
  rate_ *= ((options_.rate_noise_per_sqrt_h * sqrt_dt) * noise_).exp();

  // Update (Eq. 22) with the Student-t likelihood L_i ∝ q_i^{−(ν+1)/2}, q_i = 1 + (y − x_i)²/(ν σ²) ≥ 1,
  // scaled by the best particle (q_min) so that the largest factor is exactly 1 (no underflow of all).
  const double nu = options_.student_t_dof;
  const double inv_scale = 1.0 / (nu * noise_std * noise_std);
  lik_ = 1.0 + (y - level_).square() * inv_scale;  // q_i
  lik_ /= lik_.minCoeff();                         // q_i / q_min ≥ 1
  const int k = static_cast<int>(nu + 1.0);
  if (static_cast<double>(k) == nu + 1.0 && k >= 1 && k <= 64) {
    // Integer ν: (q/q_min)^{−k/2} = s^k with s = (q/q_min)^{−1/2}, by binary powering (sqrt and products,
    // no transcendental functions).
    noise_ = lik_.rsqrt();
    lik_.setOnes();
    for (int e = k; e > 0; e >>= 1) {
      if (e & 1) lik_ *= noise_;
      if (e > 1) noise_ *= noise_;
    }
    weight_ *= lik_;
  } else {
    weight_ *= ((-0.5 * (nu + 1.0)) * lik_.log()).exp();
  }
  const double total = weight_.sum();
  if (total > 0.0 && std::isfinite(total)) {
    weight_ /= total;
  } else {
    weight_.setConstant(1.0 / static_cast<double>(weight_.size()));  // cannot happen after max-shift; safe
  }

  FilterStepStats stats;
  stats.effective_sample_size = effective_sample_size(weight_);
  if (stats.effective_sample_size < options_.ess_resample_fraction * static_cast<double>(weight_.size())) {
    resample_systematic(source.uniform01());
    stats.resampled = true;
  }
  return stats;
}

template void ParticleFilter::initialize_from<EngineVariates>(EngineVariates&, double, double);
template void ParticleFilter::initialize_from<detail::VariateReader>(detail::VariateReader&, double, double);
template FilterStepStats ParticleFilter::step_from<EngineVariates>(EngineVariates&, double, double, double, double);
template FilterStepStats ParticleFilter::step_from<detail::VariateReader>(detail::VariateReader&, double, double,
                                                                          double, double);

void ParticleFilter::resample_systematic(double u) {
  const Eigen::Index n = weight_.size();
  const double step = 1.0 / static_cast<double>(n);
  const double u0 = u * step;
  double cum = weight_(0);
  Eigen::Index i = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double target = u0 + static_cast<double>(j) * step;
    while (target > cum && i + 1 < n) cum += weight_(++i);
    level_tmp_(j) = level_(i);
    rate_tmp_(j) = rate_(i);
  }
  level_.swap(level_tmp_);
  rate_.swap(rate_tmp_);
  weight_.setConstant(step);
}

StateEstimate ParticleFilter::estimate() const {
  StateEstimate out;
  const WeightedSamplesView levels{level_, weight_};
  out.level_mean = levels.mean();
  out.level = levels.percentiles();
  out.rate_mean = (rate_ * weight_).sum();
  out.effective_sample_size = effective_sample_size(weight_);
  return out;
}

std::string ParticleFilter::rng_state() const {
  std::ostringstream os;
  os << rng_;
  return os.str();
}

bool ParticleFilter::restore(const Eigen::ArrayXd& level, const Eigen::ArrayXd& rate, const Eigen::ArrayXd& weight,
                             const std::string& rng_text) {
  const Eigen::Index n = level_.size();
  if (level.size() != n || rate.size() != n || weight.size() != n) return false;
  if (!level.allFinite() || !rate.allFinite() || !weight.allFinite()) return false;
  if ((rate <= 0.0).any() || (weight < 0.0).any() || !(weight.sum() > 0.0)) return false;
  std::mt19937_64 rng;
  std::istringstream is(rng_text);
  is >> rng;
  if (is.fail()) return false;
  level_ = level;
  rate_ = rate;
  weight_ = weight;
  rng_ = rng;
  return true;
}

}  // namespace phm::prognostics
