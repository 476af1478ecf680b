// Long-term prediction of paper §6.1 (Eq. 23 and Eq. 25): propagate the weighted particle cloud with the
// tuned Eq. 24 model until 95 % of the probability mass has failed, and read the RUL percentiles off the
// failure-probability curve.
//
// Trajectory of particle i from the prediction time t_p (its level x_i and rate factor β_i frozen at t_p):
//
//     x_i(t) = x_i + β_i·[f_{j(i)}(t) − f_{j(i)}(t_p)]
//
// where f_j is one of the Eq. 24 curves of the model-form hypotheses (ModelFitter::profile: the tuned curve
// and the constrained LS curves for every D of the grid) and j(i) is drawn i.i.d. from their profile-
// likelihood probabilities. A 100-point window cannot tell a quadratic from an exponential growth with any
// confidence, and a single tuned curve extrapolated over 3× the window gives intervals far too narrow; the
// mixture carries that uncertainty into the RUL distribution. The draw uses its own generator seeded from
// (seed, number of accepted samples), so predict() is a pure function of the state.
//
// No future process noise is added: in this model the level noise only gives the filter agility between
// samples, while the long-horizon uncertainty is the spread of (x_i, β_i, j(i)). Because B, C, D ≥ 0
// (degradation_model.hpp) and β_i > 0, every trajectory is non-decreasing.
//
// Hazard zone (Eq. 23): p(failure | x) = 0 for x ≤ H_lb, 1 for x ≥ H_up, (x − H_lb)/(H_up − H_lb) in between
// (a uniform hazard density on [H_lb, H_up]); H_lb = H_up is a hard threshold. The probability of failure
// by time t is P(t) = Σ_i w_i p(failure | x_i(t)) — the law of total probability over the weighted cloud —
// and is non-decreasing in t. On the grid t_k = t_p + k·step_h, the time at which P first reaches q is
// interpolated linearly between grid points; RUL_q = t_q − t_p (Eq. 25) for q = 5 %, 50 %, 95 %. With a
// hard threshold P(t) is the weighted fraction of particles above it, so RUL_q is the q-percentile of the
// weighted particle failure times (to within the interpolation on the step_h grid). Propagation stops when
// P ≥ 95 % (the paper's "95 % of the particles overcome the threshold") or at horizon_h.
#pragma once

#include "phm/prognostics/degradation_model.hpp"
#include "phm/prognostics/uncertainty.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <span>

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
  double step_h = 1.0;        // time grid of the propagation
  double horizon_h = 5000.0;  // give up beyond this many hours from t_p
};

enum class PredictionStatus {
  kOk,               // all three percentiles reached within the horizon
  kHorizonExceeded,  // P(t_p + horizon) < 95 %: the unreached percentiles are set to horizon_h
};

struct Prediction {
  PredictionStatus status = PredictionStatus::kHorizonExceeded;
  Percentiles rul_h{};                  // hours from t_p (Eq. 25)
  double failure_probability_now = 0.0;  // P(t_p), Eq. 23
  int steps = 0;                          // grid steps propagated
};

class Predictor {
 public:
  Predictor(const PredictorOptions& options, const HazardZone& hazard) noexcept
      : options_(options), hazard_(hazard) {}

  // hypotheses: candidate curves; hypothesis_of(i) < hypotheses.size(): the curve of particle i.
  // level, rate, weight: the posterior cloud at t_p (weights normalised).
  [[nodiscard]] Prediction predict(std::span<const DegradationModel> hypotheses, const Eigen::ArrayXi& hypothesis_of,
                                   double t_p_h, const Eigen::ArrayXd& level, const Eigen::ArrayXd& rate,
                                   const Eigen::ArrayXd& weight) const;

  // i.i.d. draw of n hypothesis indices from `probability` (inverse CDF), with std::mt19937_64(seed).
  [[nodiscard]] static Eigen::ArrayXi draw_hypotheses(const Eigen::ArrayXd& probability, Eigen::Index n,
                                                      std::uint64_t seed);

 private:
  PredictorOptions options_;
  HazardZone hazard_;
};

}  // namespace phm::prognostics
