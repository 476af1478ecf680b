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

namespace phm::anomaly {

// P(K = k) for K ~ BetaBinomial(n, alpha, beta), alpha, beta > 0.
double beta_binomial_pmf(std::size_t k, std::size_t n, double alpha, double beta);
// P(K <= k); 1 for k >= n.
double beta_binomial_cdf(std::size_t k, std::size_t n, double alpha, double beta);

// The 1-based order statistic index j = ceil(q (N + 1)), clamped to [1, N].
std::size_t threshold_rank(std::size_t baseline_size, double quantile);

// Confidence P_H0(K < k) after k exceedances in a full window of w values.
double exceedance_confidence(std::size_t k, std::size_t window, std::size_t baseline_size,
                             double quantile);

// The smallest k whose confidence reaches level, or window + 1 when none does.
std::size_t critical_exceedances(std::size_t window, std::size_t baseline_size, double quantile,
                                 double level);

}  // namespace phm::anomaly
