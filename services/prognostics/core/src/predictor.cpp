// Long-term prediction (Eq. 23, Eq. 25); see predictor.hpp for the derivation.
#include "phm/prognostics/predictor.hpp"

#include <array>
#include <cassert>
#include <cmath>
#include <random>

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

Eigen::ArrayXi Predictor::draw_hypotheses(const Eigen::ArrayXd& probability, Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::ArrayXd cdf(probability.size());
  double cum = 0.0;
  for (Eigen::Index j = 0; j < probability.size(); ++j) cdf(j) = (cum += probability(j));
  Eigen::ArrayXi out(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53 * cum;
    Eigen::Index j = 0;
    while (j + 1 < cdf.size() && cdf(j) <= u) ++j;
    out(i) = static_cast<int>(j);
  }
  return out;
}

Prediction Predictor::predict(std::span<const DegradationModel> hypotheses, const Eigen::ArrayXi& hypothesis_of,
                              double t_p_h, const Eigen::ArrayXd& level, const Eigen::ArrayXd& rate,
                              const Eigen::ArrayXd& weight) const {
  assert(level.size() == rate.size() && level.size() == weight.size() && level.size() == hypothesis_of.size());
  assert(!hypotheses.empty());
  static constexpr std::array<double, 3> kQ{0.05, 0.50, 0.95};
  std::array<double, 3> rul{options_.horizon_h, options_.horizon_h, options_.horizon_h};
  std::array<bool, 3> found{false, false, false};

  Prediction out;
  double p_prev = failure_mass(level, weight, hazard_);
  out.failure_probability_now = p_prev;
  int remaining = 3;
  for (std::size_t q = 0; q < kQ.size(); ++q) {
    if (p_prev >= kQ[q]) {
      rul[q] = 0.0;
      found[q] = true;
      --remaining;
    }
  }

  const Eigen::Index h = static_cast<Eigen::Index>(hypotheses.size());
  Eigen::ArrayXd f_p(h);
  Eigen::ArrayXd g(h);
  for (Eigen::Index j = 0; j < h; ++j) f_p(j) = hypotheses[static_cast<std::size_t>(j)].value_at_h(t_p_h);
  const int max_steps = static_cast<int>(std::ceil(options_.horizon_h / options_.step_h));
  int k = 1;
  for (; k <= max_steps && remaining > 0; ++k) {
    const double dt = static_cast<double>(k) * options_.step_h;
    for (Eigen::Index j = 0; j < h; ++j)
      g(j) = hypotheses[static_cast<std::size_t>(j)].value_at_h(t_p_h + dt) - f_p(j);
    // x_i(t) = x_i + β_i [f_j(t) − f_j(t_p)], j = j(i)
    const double p = failure_mass(level + rate * g(hypothesis_of), weight, hazard_);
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
