// exceedance_test.cpp: beta-binomial law of the number of baseline-threshold exceedances (see header).
#include "phm/anomaly/exceedance_test.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <mutex>
#include <random>

namespace phm::anomaly {

namespace {
// ln Γ(x) through lgamma_r: lgamma writes the process-wide `signgam`, a data race when detectors run
// on several threads (phm-eval's lives; ThreadSanitizer found it). The same value.
double log_gamma(double x) {
  int sign = 0;
  return ::lgamma_r(x, &sign);
}
double log_beta(double x, double y) { return log_gamma(x) + log_gamma(y) - log_gamma(x + y); }
}  // namespace

double beta_binomial_pmf(std::size_t k, std::size_t n, double alpha, double beta) {
  assert(alpha > 0.0 && beta > 0.0);
  if (k > n) return 0.0;
  const double dn = static_cast<double>(n), dk = static_cast<double>(k);
  const double log_choose = log_gamma(dn + 1.0) - log_gamma(dk + 1.0) - log_gamma(dn - dk + 1.0);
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

double exceedance_confidence(std::size_t k, std::size_t window, std::size_t baseline_size, double quantile) {
  if (k == 0) return 0.0;
  const std::size_t j = threshold_rank(baseline_size, quantile);
  const double alpha = static_cast<double>(baseline_size - j + 1);  // U = 1 - F(tau) ~ Beta(N-j+1, j)
  const double beta = static_cast<double>(j);
  return beta_binomial_cdf(k - 1, window, alpha, beta);
}

std::size_t critical_exceedances(std::size_t window, std::size_t baseline_size, double quantile, double level) {
  for (std::size_t k = 1; k <= window; ++k) {
    if (exceedance_confidence(k, window, baseline_size, quantile) >= level) return k;
  }
  return window + 1;
}

namespace {

std::vector<double> compute_series_level(const SeriesLevelKey& key) {
  const std::size_t n = key.baseline_size, w = key.window, h = key.horizon;
  const std::size_t j = threshold_rank(n, key.quantile);
  std::mt19937_64 rng(key.seed);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<std::size_t> max_count_histogram(w + 1, 0);
  std::vector<double> baseline(n);
  std::vector<unsigned char> ring(w);
  for (std::size_t r = 0; r < key.runs; ++r) {
    for (double& x : baseline) x = uniform();
    std::nth_element(baseline.begin(), baseline.begin() + static_cast<std::ptrdiff_t>(j - 1), baseline.end());
    const double tau = baseline[j - 1];
    std::size_t count = 0, max_count = 0;
    for (std::size_t t = 0; t < h + w - 1; ++t) {
      const unsigned char e = uniform() > tau ? 1 : 0;
      if (t >= w) count -= ring[t % w];
      ring[t % w] = e;
      count += e;
      if (t + 1 >= w) max_count = std::max(max_count, count);
    }
    ++max_count_histogram[max_count];
  }
  // C_H(k) = P(M < k) = sum_{m < k} P(M = m).
  std::vector<double> c(w + 2, 0.0);
  std::size_t below = 0;
  for (std::size_t k = 1; k <= w; ++k) {
    below += max_count_histogram[k - 1];
    c[k] = static_cast<double>(below) / static_cast<double>(key.runs);
  }
  c[w + 1] = 1.0;
  return c;
}

}  // namespace

std::shared_ptr<const std::vector<double>> series_level_confidence(const SeriesLevelKey& key) {
  assert(key.window >= 1 && key.horizon >= 1 && key.runs >= 1 && key.baseline_size >= 1);
  static std::mutex mutex;
  static std::vector<std::pair<SeriesLevelKey, std::shared_ptr<const std::vector<double>>>> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [k, table] : cache) {
      if (k == key) return table;
    }
  }
  auto table = std::make_shared<const std::vector<double>>(compute_series_level(key));
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [k, t] : cache) {
    if (k == key) return t;  // another thread computed the same table meanwhile
  }
  cache.emplace_back(key, table);
  return table;
}

}  // namespace phm::anomaly
