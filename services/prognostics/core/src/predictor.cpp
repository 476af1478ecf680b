// Long-term prediction (Eq. 23, Eq. 25); see predictor.hpp for the derivation.
#include "phm/prognostics/predictor.hpp"

#include <array>
#include <cassert>
#include <cmath>

namespace phm::prognostics {

namespace {
// Eq. 23 over the weighted cloud: Σ_i w_i p(failure | x_i). Takes an expression so that the propagated
// levels x_i(t) are never materialised (no allocation per grid step).
template <typename Levels>
double failure_mass(const Eigen::ArrayBase<Levels>& x, const Eigen::ArrayXd& weight, const HazardZone& hz) {
  if (hz.upper > hz.lower) {
    const double inv = 1.0 / (hz.upper - hz.lower);
    return (weight * ((x - hz.lower) * inv).max(0.0).min(1.0)).sum();
  }
  return (x >= hz.upper).select(weight, 0.0).sum();  // hard threshold
}
}  // namespace

Prediction Predictor::predict(const CurveSamples& curves, double t_p_h, const Eigen::ArrayXd& level,
                              const Eigen::ArrayXd& rate, const Eigen::ArrayXd& weight) const {
  assert(level.size() == rate.size() && level.size() == weight.size());
  assert(curves.b.size() == level.size() && curves.c_ref.size() == level.size() &&
         curves.hypothesis.size() == level.size());
  static constexpr std::array<double, 3> kQ{0.05, 0.50, 0.95};
  std::array<double, 3> rul{options_.horizon_h, options_.horizon_h, options_.horizon_h};
  std::array<bool, 3> found{false, false, false};

  Prediction out;
  const double p_now = failure_mass(level, weight, hazard_);
  out.failure_probability_now = p_now;
  int remaining = 3;
  for (std::size_t q = 0; q < kQ.size(); ++q) {
    if (p_now >= kQ[q]) {
      rul[q] = 0.0;
      found[q] = true;
      --remaining;
    }
  }

  // Growth of particle i from t_p: b_i·(τ² − τ_p²) + c_i·(e^{D_j (τ − τ_r)} − e^{D_j (τ_p − τ_r)}), j = j(i).
  const Eigen::Index h = curves.d.size();
  const double tau_p = (t_p_h - curves.origin_h) / curves.time_scale_h;
  const Eigen::ArrayXd e_p = ((tau_p - curves.tau_ref) * curves.d).min(700.0).exp();
  Eigen::ArrayXd e_growth(h);
  // β_i·b_i and β_i·c_i are fixed over the propagation.
  const Eigen::ArrayXd rb = rate * curves.b;
  const Eigen::ArrayXd rc = rate * curves.c_ref;
  // P(t_p + dt): Eq. 23 summed over the cloud; x_i(t) = x_i + β_i [f_i(t) − f_i(t_p)].
  int evaluations = 0;
  const auto mass_at = [&](double dt) -> double {
    ++evaluations;
    const double tau = (t_p_h + dt - curves.origin_h) / curves.time_scale_h;
    e_growth = ((tau - curves.tau_ref) * curves.d).min(700.0).exp() - e_p;
    const double q_growth = tau * tau - tau_p * tau_p;
    return failure_mass(level + rb * q_growth + rc * e_growth(curves.hypothesis), weight, hazard_);
  };
  const int max_steps = static_cast<int>(std::ceil(options_.horizon_h / options_.step_h));
  int k = 1;
  for (; k <= max_steps && remaining > 0; ++k) {
    const double dt_hi = std::min(static_cast<double>(k) * options_.step_h, options_.horizon_h);
    const double dt_lo = static_cast<double>(k - 1) * options_.step_h;
    const double p = mass_at(dt_hi);
    for (std::size_t q = 0; q < kQ.size(); ++q) {
      if (found[q] || p < kQ[q]) continue;
      // P is non-decreasing: bisect [dt_lo, dt_hi] (P(lo) < q ≤ P(hi)) down to resolution_h.
      double lo = dt_lo;
      double hi = dt_hi;
      while (hi - lo > options_.resolution_h) {
        const double mid = 0.5 * (lo + hi);
        (mass_at(mid) >= kQ[q] ? hi : lo) = mid;
      }
      rul[q] = hi;
      found[q] = true;
      --remaining;
    }
  }
  out.evaluations = evaluations;
  out.steps = k - 1;
  out.rul_h = Percentiles{rul[0], rul[1], rul[2]};
  out.status = remaining == 0 ? PredictionStatus::kOk : PredictionStatus::kHorizonExceeded;
  return out;
}

}  // namespace phm::prognostics
