// Long-term prediction (Eq. 23, Eq. 25); see predictor.hpp for the derivation.
#include "phm/prognostics/predictor.hpp"

#include <array>
#include <cassert>
#include <cmath>

namespace phm::prognostics {

double Predictor::failure_mass(const Eigen::ArrayXd& x, const Eigen::ArrayXd& weight) const {
  if (hazard_.upper > hazard_.lower) {
    const double inv = 1.0 / (hazard_.upper - hazard_.lower);
    return (weight * ((x - hazard_.lower) * inv).max(0.0).min(1.0)).sum();  // Eq. 23
  }
  return (x >= hazard_.upper).select(weight, 0.0).sum();  // Eq. 23, hard threshold
}

Prediction Predictor::predict(const DegradationModel& model, double t_p_h, const Eigen::ArrayXd& level,
                              const Eigen::ArrayXd& rate, const Eigen::ArrayXd& weight) const {
  assert(level.size() == rate.size() && level.size() == weight.size());
  static constexpr std::array<double, 3> kQ{0.05, 0.50, 0.95};
  std::array<double, 3> rul{options_.horizon_h, options_.horizon_h, options_.horizon_h};
  std::array<bool, 3> found{false, false, false};

  Prediction out;
  double p_prev = failure_mass(level, weight);
  out.failure_probability_now = p_prev;
  int remaining = 3;
  for (std::size_t q = 0; q < kQ.size(); ++q) {
    if (p_prev >= kQ[q]) {
      rul[q] = 0.0;
      found[q] = true;
      --remaining;
    }
  }

  const double f_p = model.value_at_h(t_p_h);
  const int max_steps = static_cast<int>(std::ceil(options_.horizon_h / options_.step_h));
  Eigen::ArrayXd x(level.size());
  int k = 1;
  for (; k <= max_steps && remaining > 0; ++k) {
    const double dt = static_cast<double>(k) * options_.step_h;
    const double g = model.value_at_h(t_p_h + dt) - f_p;
    x = level + rate * g;
    const double p = failure_mass(x, weight);
    for (std::size_t q = 0; q < kQ.size(); ++q) {
      if (!found[q] && p >= kQ[q]) {
        // Linear interpolation of P between t_{k−1} and t_k (P is non-decreasing, p > p_prev here).
        const double frac = (kQ[q] - p_prev) / (p - p_prev);
        rul[q] = std::min(dt - options_.step_h + frac * options_.step_h, options_.horizon_h);
        found[q] = true;
        --remaining;
      }
    }
    p_prev = p;
  }
  out.steps = k - 1;
  out.rul_h = Percentiles{rul[0], rul[1], rul[2]};
  out.status = remaining == 0 ? PredictionStatus::kOk : PredictionStatus::kHorizonExceeded;
  return out;
}

}  // namespace phm::prognostics
