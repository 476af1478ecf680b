// Long-term prediction of paper §6.1 (Eq. 23 and Eq. 25): propagate the weighted particle cloud with the
// tuned Eq. 24 model until 95 % of the probability mass has failed, and read the RUL percentiles off the
// failure-probability curve.
//
// Trajectory of particle i from the prediction time t_p (its level x_i and rate factor β_i frozen at t_p):
//
//     x_i(t) = x_i + β_i·[f_i(t) − f_i(t_p)]
//
// where f_i is particle i's own Eq. 24 growth curve drawn by ModelFitter::sample_curves: a hypothesis over D
// from the profile likelihood of the window, then (B, C_r) from their Gaussian posterior given D. A 100-point
// window cannot tell a quadratic from an exponential growth with any confidence, and a single tuned curve
// extrapolated over 3× the window gives intervals far too narrow; the per-particle curves carry that
// uncertainty into the RUL distribution. The draw uses its own generator seeded from (seed, number of
// accepted samples), so predict() is a pure function of the state.
//
// No future process noise is added: in this model the level noise only gives the filter agility between
// samples, while the long-horizon uncertainty is the spread of (x_i, β_i, f_i). Because B, C, D ≥ 0
// (degradation_model.hpp) and β_i > 0, every trajectory is non-decreasing.
//
// Hazard zone (Eq. 23): p(failure | x) = 0 for x ≤ H_lb, 1 for x ≥ H_up, (x − H_lb)/(H_up − H_lb) in between
// (a uniform hazard density on [H_lb, H_up]); H_lb = H_up is a hard threshold. The probability of failure
// by time t is P(t) = Σ_i w_i p(failure | x_i(t)) — the law of total probability over the weighted cloud —
// and is non-decreasing in t. The cloud is propagated on the grid t_k = t_p + k·step_h; when P(t_k) first
// reaches q, the crossing inside [t_{k−1}, t_k] is located by bisection on the exact P(t) to resolution_h,
// and RUL_q = t_q − t_p (Eq. 25) for q = 5 %, 50 %, 95 % (t_q: the earliest time found with P ≥ q). With a
// hard threshold P(t) is the weighted fraction of particles above it, so RUL_q is the q-percentile of the
// weighted particle failure times (to within resolution_h). Propagation stops when P ≥ 95 % (the paper's
// "95 % of the particles overcome the threshold") or at horizon_h.
#pragma once

#include "phm/prognostics/degradation_model.hpp"
#include "phm/prognostics/uncertainty.hpp"

#include <Eigen/Core>

namespace phm::prognostics {

struct HazardZone {
  double lower = 24.0;  // H_lb, feature units
  double upper = 24.0;  // H_up ≥ H_lb
  // Eq. 23: p(failure | x).
  [[nodiscard]] double failure_probability(double x) const noexcept {
    if (x >= upper) return 1.0;
    if (x <= lower) return 0.0;
    return (x - lower) / (upper - lower);
  }
};

struct PredictorOptions {
  double step_h = 8.0;         // time grid of the propagation
  double resolution_h = 0.05;  // bisection tolerance of each percentile crossing
  double horizon_h = 5000.0;   // give up beyond this many hours from t_p
};

enum class PredictionStatus {
  kOk,               // all three percentiles reached within the horizon
  kHorizonExceeded,  // P(t_p + horizon) < 95 %: the unreached percentiles are set to horizon_h
};

struct Prediction {
  PredictionStatus status = PredictionStatus::kHorizonExceeded;
  Percentiles rul_h{};                   // hours from t_p (Eq. 25)
  double failure_probability_now = 0.0;  // P(t_p), Eq. 23
  int steps = 0;                         // grid steps propagated
  int evaluations = 0;                   // evaluations of P(t) (grid steps + bisection)
};

class Predictor {
 public:
  Predictor(const PredictorOptions& options, const HazardZone& hazard) noexcept : options_(options), hazard_(hazard) {}

  // curves: per-particle growth curves (sample_curves); level, rate, weight: the posterior cloud at t_p
  // (weights normalised). Allocates a few arrays of the particle count; no allocation per grid step.
  [[nodiscard]] Prediction predict(const CurveSamples& curves, double t_p_h, const Eigen::ArrayXd& level,
                                   const Eigen::ArrayXd& rate, const Eigen::ArrayXd& weight) const;

 private:
  PredictorOptions options_;
  HazardZone hazard_;
};

}  // namespace phm::prognostics
