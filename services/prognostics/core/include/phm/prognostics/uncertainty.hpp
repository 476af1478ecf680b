// Uncertainty as a first-class type (GSAP/ProgPy vocabulary): weighted samples and their percentiles.
// The prognoser reports percentiles of WEIGHTED particles, never of the unweighted cloud.
#pragma once

#include <Eigen/Core>

namespace phm::prognostics {

// The 5 %, 50 % and 95 % points of a distribution.
struct Percentiles {
  double p05 = 0.0;
  double p50 = 0.0;
  double p95 = 0.0;
};

// Read-only view of weighted samples: values(i) has probability mass weights(i); weights sum to 1.
struct WeightedSamplesView {
  const Eigen::ArrayXd& values;
  const Eigen::ArrayXd& weights;

  [[nodiscard]] double mean() const { return (values * weights).sum(); }
  // Inverse of the weighted empirical CDF: the smallest sample value v with Σ_{values ≤ v} w ≥ q.
  // q in (0, 1]. Sorts a copy of the indices (allocates; not for the per-update hot path).
  [[nodiscard]] double percentile(double q) const;
  [[nodiscard]] Percentiles percentiles() const;
};

// Effective sample size 1 / Σ w² of normalised weights (Kong–Liu–Wong).
[[nodiscard]] inline double effective_sample_size(const Eigen::ArrayXd& weights) {
  return 1.0 / weights.square().sum();
}

}  // namespace phm::prognostics
