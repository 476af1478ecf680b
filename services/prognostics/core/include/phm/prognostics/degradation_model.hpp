// Degradation model of paper Eq. 24, f(t) = A + B·t² + C·e^{D·t}, and its on-line tuning over a moving
// window of the last N feature values (paper §6: "recursive least square algorithm over a moving time window
// involving the last 100 data points"; §7 discusses 30).
//
// Time. t is flight hours since the ORIGIN of the series, the first sample the prognoser ever received (the
// first sample of the history given at detection, or the first observed one). Internally the model works in
// scaled time τ = (t − t0) / T_s with T_s = time_scale_h (100 h by default), so that τ, τ² and D·τ stay O(1–100)
// over a degradation of a few hundred hours, and the exponential term is anchored at a reference time τ_r (the
// newest sample of the window at the last fit):
//
//     f(τ) = A + B·τ² + C_r·e^{D·(τ − τ_r)}                     (Eq. 24 with C = C_r·e^{−D·τ_r})
//
// so that the exponential column is ≤ 1 inside the window whatever the age of the series. In hours
// (reported): a = A, b = B / T_s², c = C_r·e^{−D·τ_r}, d = D / T_s.
//
// Fit. For fixed D the model is linear in (A, B, C_r): a column-equilibrated, ridge-regularised 3×3 least
// squares, solved exactly under B ≥ 0 and C_r ≥ 0 by enumerating the four active sets. D is tuned by a bounded
// Levenberg–Marquardt step on the profile (variable projection): the D-component of the joint Gauss–Newton
// step, accepted only if the profile residual decreases. D is bounded to [D_min, D_max] (D_max =
// max_exp_rate_per_h·T_s, D_min = min_exp_rate_per_h·T_s). A coarse log-spaced grid over the bounds gives the initial guess
// on the first fit and every `grid_search_every` fits (to leave a local minimum); otherwise the previous D
// warm-starts the search. Everything is deterministic.
//
// The same grid, weighted by the profile likelihood, is the model-form uncertainty of the prediction
// (ModelFitter::profile).
//
// Why the bounds: a turn-to-turn short only grows, so the feature is non-decreasing. With t ≥ 0, B ≥ 0,
// C ≥ 0, D ≥ 0 we get f'(t) = 2Bt + CDe^{Dt} ≥ 0: the fitted model cannot predict a healing fault, the
// long-term prediction is monotone (so "time to reach the threshold" is well defined), and the exponential
// cannot blow up faster than D_max allows (e^{D_max·horizon} stays far from overflow for the default horizon).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace phm::prognostics {

// Parameters in scaled time (see the file comment). Plain data so that it serialises exactly.
struct ModelParameters {
  double a = 0.0;        // A, feature units
  double b = 0.0;        // B, feature units per τ²
  double c_ref = 0.0;    // C_r, value of the exponential term at τ_r, feature units
  double d = 0.0;        // D, 1/τ
  double tau_ref = 0.0;  // τ_r
};

// Eq. 24 in the parameterisation above, with unit conversion to hours.
class DegradationModel {
 public:
  DegradationModel() = default;
  DegradationModel(const ModelParameters& params, double origin_h, double time_scale_h) noexcept
      : params_(params), origin_h_(origin_h), time_scale_h_(time_scale_h) {}

  [[nodiscard]] double tau(double t_h) const noexcept { return (t_h - origin_h_) / time_scale_h_; }
  // f at flight hours t_h (Eq. 24). The exponent is clamped at 700 so that it never returns inf.
  [[nodiscard]] double value_at_h(double t_h) const noexcept { return value_at_tau(tau(t_h)); }
  [[nodiscard]] double value_at_tau(double tau) const noexcept;

  // Eq. 24 coefficients in hours relative to the origin: f(t) = a + b (t−t0)² + c e^{d (t−t0)}.
  [[nodiscard]] double a() const noexcept { return params_.a; }
  [[nodiscard]] double b_per_h2() const noexcept { return params_.b / (time_scale_h_ * time_scale_h_); }
  [[nodiscard]] double c() const noexcept;
  [[nodiscard]] double d_per_h() const noexcept { return params_.d / time_scale_h_; }

  [[nodiscard]] const ModelParameters& parameters() const noexcept { return params_; }
  [[nodiscard]] double origin_h() const noexcept { return origin_h_; }
  [[nodiscard]] double time_scale_h() const noexcept { return time_scale_h_; }

 private:
  ModelParameters params_{};
  double origin_h_ = 0.0;
  double time_scale_h_ = 1.0;
};

// Options of the window fit; part of PrognoserConfig.
struct ModelFitOptions {
  double time_scale_h = 100.0;       // T_s
  double max_exp_rate_per_h = 0.05;  // D_max / T_s: fastest e-folding 20 h
  double min_exp_rate_per_h = 5e-4;  // D_min / T_s: slowest e-folding 2000 h (≈ linear over the horizon)
  double ridge = 1e-10;              // Tikhonov term on the equilibrated normal equations
  int lm_iterations = 2;             // LM iterations on D per fit (warm start)
  int grid_points = 32;              // log-spaced D grid for the initial guess
  int grid_search_every = 25;        // re-run the grid every k fits (0: only on the first fit)
};

// Result of one fit over the window.
struct FitResult {
  ModelParameters params{};                              // constrained (B, C_r ≥ 0) least-squares solution
  double ssr = 0.0;                                      // sum of squared residuals over the window
  std::size_t points = 0;                                // window size used
  Eigen::Vector3d theta_free = Eigen::Vector3d::Zero();  // unconstrained (A, B, C_r) for this D
  Eigen::Matrix3d cov_unit = Eigen::Matrix3d::Zero();    // (ΦᵀΦ)⁻¹ (regularised): Cov = σ²·cov_unit
};

// Per-particle growth curves for the long-term prediction (all fitted on the same window, so they share
// τ_r): particle i follows f_i(τ) = A + b(i)·τ² + c_ref(i)·e^{d(hypothesis(i))·(τ − τ_r)}.
struct CurveSamples {
  Eigen::ArrayXd b;
  Eigen::ArrayXd c_ref;
  Eigen::ArrayXi hypothesis;   // index into d
  Eigen::ArrayXd d;            // D of each hypothesis
  Eigen::ArrayXd probability;  // profile-likelihood probability of each hypothesis
  double tau_ref = 0.0;
  double origin_h = 0.0;
  double time_scale_h = 1.0;
};

// Fits Eq. 24 over a window. Stateless apart from scratch buffers sized once (no allocation per fit once the
// window capacity is reached).
class ModelFitter {
 public:
  explicit ModelFitter(const ModelFitOptions& options, std::size_t capacity);

  // tau[i], y[i], i < n: the window in scaled time, oldest first, strictly increasing tau.
  // warm_d: previous D (ignored when run_grid). Requires n ≥ 5.
  [[nodiscard]] FitResult fit(const double* tau, const double* y, std::size_t n, double warm_d, bool run_grid);

  // Exact constrained linear solve for fixed D (exposed for tests).
  [[nodiscard]] FitResult solve_linear(const double* tau, const double* y, std::size_t n, double d);

  // Parameter and model-form uncertainty for the long-term prediction, `count` curves drawn with
  // std::mt19937_64(seed):
  //  * hypotheses over D: the tuned D (entry 0) and every D of the grid, with probabilities proportional to
  //    the profile likelihood exp(−(SSR(D) − SSR_min) / 2σ²) (prior uniform in log D over the bounds) —
  //    curves that fit the window almost equally well but extrapolate differently (quadratic-like vs
  //    exponential) keep their share of the mass;
  //  * given D, (A, B, C_r) ~ N(θ_free, σ²(ΦᵀΦ)⁻¹) truncated to B, C_r ≥ 0 (rejection, 16 tries, then the
  //    constrained LS solution): the flat-prior Gaussian posterior of the linear part.
  [[nodiscard]] CurveSamples sample_curves(const double* tau, const double* y, std::size_t n, double noise_std,
                                           double tuned_d, double origin_h, Eigen::Index count, std::uint64_t seed);

  [[nodiscard]] double grid_d(int i) const noexcept;  // i-th point of the log-spaced D grid
  [[nodiscard]] double d_min() const noexcept { return d_min_; }
  [[nodiscard]] double d_max() const noexcept { return d_max_; }

 private:
  ModelFitOptions options_;
  double d_min_;
  double d_max_;
  Eigen::ArrayXd exp_col_;  // scratch: e^{D(τ−τ_r)} over the window
  Eigen::ArrayXd jd_col_;   // scratch: ∂f/∂D
  Eigen::ArrayXd res_col_;  // scratch: residuals
};

}  // namespace phm::prognostics
