// Sequential importance resampling (SIR) particle filter of paper §6 (Eq. 20–22), the observer of the
// prognoser: initialize / step / estimate.
//
// State of particle i: the degradation level x_i (feature units, the noise-free feature) and a positive rate
// factor β_i that scales the increments of the tuned Eq. 24 model. Between two samples at t_{k−1} and t_k
// (Δt hours apart) the process model (prediction, Eq. 20) is
//
//     x_i ← x_i + β_i·Δf + s_i·ξ_i,                           ξ_i ~ N(0, 1),  Δf = f(t_k) − f(t_{k−1})
//     β_i ← β_i·exp(σ_β·√Δt·η_i),                             η_i ~ N(0, 1)   (log-normal random walk)
//
//     s_i² = σ_x²·Δt + κ²·(β_i·Δf)²/Δt
//
// with σ_x = level_noise_ratio·σ_y (σ_y: the measurement noise scale, estimated from the window fit
// residuals) and κ = increment_noise_ratio (√h). The second term is the randomness of the growth itself:
// under Eq. 7 each flight's increment of ln W_f is γ·Δt with γ = β e^{α T_w} drawn by that flight's
// temperatures (§5.1), so the spread of an increment is proportional to its mean, and over Δt hours of
// independent flights its standard deviation is κ·(mean increment)/√Δt (docs/services/prognostics.md,
// "Growth noise"). κ = 0 leaves only σ_x. The measurement model is y = x + σ_y·ν with ν Student-t with `student_t_dof` degrees of
// freedom (heavy tails: one outlying pre-flight check does not collapse the cloud), so the weight update of
// Eq. 22 is
//
//     w_i ← w_i · (1 + (y − x_i)² / (ν σ_y²))^{−(ν+1)/2}
//
// computed relative to the best particle (largest factor exactly 1) and normalised; for integer ν by
// square roots and products only (ν = 4: (1/√q)⁵), otherwise by log/exp. The posterior of Eq. 21 is the weighted cloud. When the
// effective sample size 1/Σw² falls below ess_resample_fraction·N the cloud is resampled by SYSTEMATIC
// resampling (one uniform u ~ U[0, 1/N), copies of particle i = #{j : u + j/N ∈ [W_{i−1}, W_i)}, W the
// cumulative weights); it has the lowest variance of the O(N) schemes and uses one random number.
//
// Randomness: a std::mt19937_64 owned by the filter (its state is part of the filter state and serialises);
// normal variates are drawn by the Marsaglia polar method from the engine's 64-bit output, so the sequence
// depends on the engine state only (no distribution object with a hidden cached value).
//
// Memory: particles are Eigen arrays sized once; step() does not allocate.
#pragma once

#include "phm/prognostics/random.hpp"
#include "phm/prognostics/uncertainty.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <string>

namespace phm::prognostics {

struct ParticleFilterOptions {
  int particle_count = 500;
  double ess_resample_fraction = 0.5;   // resample when ESS < fraction · N
  double student_t_dof = 4.0;           // ν of the measurement noise
  double level_noise_ratio = 0.05;      // σ_x per √h, as a fraction of σ_y
  double increment_noise_ratio = 0.0;   // κ, √h: spread of the growth, relative to its mean (0: none)
  double rate_noise_per_sqrt_h = 0.01;  // σ_β, log-rate random walk per √h
  double initial_rate_spread = 0.2;     // std of log β at initialisation
  std::uint64_t seed = 42;
};

// Per-step diagnostics returned by step().
struct FilterStepStats {
  double effective_sample_size = 0.0;  // after the weight update, before resampling
  bool resampled = false;
};

// Summary of the posterior (Eq. 21).
struct StateEstimate {
  double level_mean = 0.0;
  Percentiles level{};
  double rate_mean = 0.0;
  double effective_sample_size = 0.0;
};

class ParticleFilter {
 public:
  explicit ParticleFilter(const ParticleFilterOptions& options);

  // Draws the initial cloud: x ~ N(level, level_std²), log β ~ N(0, initial_rate_spread²), equal weights.
  void initialize(double level, double level_std);

  // One SIR cycle (Eq. 20–22): propagate with the model increment over dt_h, weight with measurement y
  // under noise scale noise_std (> 0), resample on low ESS. Does not allocate.
  FilterStepStats step(double model_increment, double dt_h, double y, double noise_std);

  // The same, drawing from `source` (uniform01, polar_pair as EngineVariates) instead of the filter's own
  // engine, which is left untouched; set_engine() then gives the filter the engine state after the draws.
  // Instantiated for EngineVariates and detail::VariateReader (Prognoser::initialize with two threads).
  template <class Source>
  void initialize_from(Source& source, double level, double level_std);
  template <class Source>
  FilterStepStats step_from(Source& source, double model_increment, double dt_h, double y, double noise_std);
  [[nodiscard]] const std::mt19937_64& engine() const noexcept { return rng_; }
  void set_engine(const std::mt19937_64& engine) { rng_ = engine; }

  [[nodiscard]] StateEstimate estimate() const;
  [[nodiscard]] double level_mean() const { return (level_ * weight_).sum(); }

  [[nodiscard]] const Eigen::ArrayXd& level() const noexcept { return level_; }
  [[nodiscard]] const Eigen::ArrayXd& rate() const noexcept { return rate_; }
  [[nodiscard]] const Eigen::ArrayXd& weight() const noexcept { return weight_; }
  [[nodiscard]] const ParticleFilterOptions& options() const noexcept { return options_; }

  // RNG state as the text of operator<<, and its restoration (for exact persistence).
  [[nodiscard]] std::string rng_state() const;
  // Restores a saved cloud; returns false (and leaves the filter unchanged) on size mismatch, non-finite or
  // non-positive values, or an unreadable RNG text.
  bool restore(const Eigen::ArrayXd& level, const Eigen::ArrayXd& rate, const Eigen::ArrayXd& weight,
               const std::string& rng_text);

 private:
  void resample_systematic(double u);  // u ~ U[0, 1)

  ParticleFilterOptions options_;
  std::mt19937_64 rng_;
  Eigen::ArrayXd level_;
  Eigen::ArrayXd rate_;
  Eigen::ArrayXd weight_;
  // Scratch, sized once.
  Eigen::ArrayXd noise_;
  NormalBatch normal_batch_;
  Eigen::ArrayXd lik_;
  Eigen::ArrayXd level_tmp_;
  Eigen::ArrayXd rate_tmp_;
};

}  // namespace phm::prognostics
