// exceedance_test.cpp: beta-binomial law of the number of baseline-threshold exceedances (see header).
#include "phm/anomaly/exceedance_test.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace phm::anomaly {

namespace {
double log_beta(double x, double y) { return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y); }
}  // namespace

double beta_binomial_pmf(std::size_t k, std::size_t n, double alpha, double beta) {
  assert(alpha > 0.0 && beta > 0.0);
  if (k > n) return 0.0;
  const double dn = static_cast<double>(n), dk = static_cast<double>(k);
  const double log_choose = std::lgamma(dn + 1.0) - std::lgamma(dk + 1.0) - std::lgamma(dn - dk + 1.0);
  return std::exp(log_choose + log_beta(dk + alpha, dn - dk + beta) - log_beta(alpha, beta));
}

double beta_binomial_cdf(std::size_t k, std::size_t n, double alpha, double beta) {
  if (k >= n) return 1.0;
  double s = 0.0;
  for (std::size_t i = 0; i <= k; ++i) s += beta_binomial_pmf(i, n, alpha, beta);
  return std::min(s, 1.0);
}

std::size_t threshold_rank(std::size_t baseline_size, double quantile) {
  assert(baseline_size >= 1);
  const double j = std::ceil(quantile * static_cast<double>(baseline_size + 1));
  return static_cast<std::size_t>(std::clamp(j, 1.0, static_cast<double>(baseline_size)));
}

double exceedance_confidence(std::size_t k, std::size_t window, std::size_t baseline_size,
                             double quantile) {
  if (k == 0) return 0.0;
  const std::size_t j = threshold_rank(baseline_size, quantile);
  const double alpha = static_cast<double>(baseline_size - j + 1);  // U = 1 - F(tau) ~ Beta(N-j+1, j)
  const double beta = static_cast<double>(j);
  return beta_binomial_cdf(k - 1, window, alpha, beta);
}

std::size_t critical_exceedances(std::size_t window, std::size_t baseline_size, double quantile,
                                 double level) {
  for (std::size_t k = 1; k <= window; ++k) {
    if (exceedance_confidence(k, window, baseline_size, quantile) >= level) return k;
  }
  return window + 1;
}

}  // namespace phm::anomaly
