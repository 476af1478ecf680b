// exceedance_test.hpp: the distribution-free statistics of the data-driven detector (paper §5.2).
//
// Baseline x_1..x_N (healthy, i.i.d. with a continuous distribution F), threshold tau = x_(j), the j-th
// smallest, j = ceil(q (N + 1)), so that E[F(tau)] = j / (N + 1) >= q: tau "covers q of the baseline
// distribution". A new healthy value exceeds tau with probability U = 1 - F(tau) ~ Beta(N - j + 1, j),
// whatever F is. The number K of exceedances among W recent healthy values is then exactly
// beta-binomial: K ~ BetaBinomial(W, N - j + 1, j). The detection confidence after k exceedances is
// P_H0(K < k), the probability that healthy data would have exceeded the threshold less often; the
// flag is raised when it reaches the confidence level, i.e. when the p-value P_H0(K >= k) <= 1 - level.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace phm::anomaly {

// P(K = k) for K ~ BetaBinomial(n, alpha, beta), alpha, beta > 0.
double beta_binomial_pmf(std::size_t k, std::size_t n, double alpha, double beta);
// P(K <= k); 1 for k >= n.
double beta_binomial_cdf(std::size_t k, std::size_t n, double alpha, double beta);

// The 1-based order statistic index j = ceil(q (N + 1)), clamped to [1, N].
std::size_t threshold_rank(std::size_t baseline_size, double quantile);

// Confidence P_H0(K < k) after k exceedances in a full window of w values.
double exceedance_confidence(std::size_t k, std::size_t window, std::size_t baseline_size, double quantile);

// The smallest k whose confidence reaches level, or window + 1 when none does.
std::size_t critical_exceedances(std::size_t window, std::size_t baseline_size, double quantile, double level);

// ---- Series level: the false-alarm rate of a whole healthy life, not of one decision ---------------
//
// A detector that decides after every test makes hundreds of correlated decisions over a life; at a
// per-decision level of 95 % a healthy series is almost sure to raise a false flag some time (for W = 50,
// N = 100, q = 0.95 the chance within 600 decisions is about 0.4). The series-level confidence after k
// exceedances is instead
//     C_H(k) = P_H0( no window among the first H decisions of a healthy series has >= k exceedances ),
// so a flag at C_H(k) >= level keeps the false-alarm probability of a healthy series below 1 - level over
// H decisions. The law of the maximum of the overlapping window counts has no simple closed form; it is
// computed by Monte Carlo on the exact null model (distribution-free: by the probability integral
// transform, baseline and new healthy values are i.i.d. uniforms): N baseline uniforms give the threshold
// (the j-th smallest), then H + W - 1 uniforms, and the maximum window count M is recorded. With `runs`
// replications the standard error of C_H near 0.95 is sqrt(0.05 * 0.95 / runs) (0.0015 for 20000).
// Deterministic: std::mt19937_64 seeded with `seed`, uniforms from the top 53 bits.
struct SeriesLevelKey {
  std::size_t window = 0, baseline_size = 0, horizon = 0, runs = 0;
  double quantile = 0.0;
  std::uint64_t seed = 0;
  bool operator==(const SeriesLevelKey&) const = default;
};

// confidence[k] = C_H(k) for k = 0..window+1 (confidence[0] = 0: K >= 0 always holds), non-decreasing,
// confidence[window + 1] = 1. Tables are cached per key for the life of the process (thread-safe), so many
// detectors with one configuration compute it once.
std::shared_ptr<const std::vector<double>> series_level_confidence(const SeriesLevelKey& key);

}  // namespace phm::anomaly
