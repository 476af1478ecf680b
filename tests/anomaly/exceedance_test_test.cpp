// exceedance_test_test.cpp: the beta-binomial law of threshold exceedances, by hand values and by
// simulation of the distribution-free claim.
#include "phm/anomaly/exceedance_test.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "synthetic.hpp"

namespace phm::anomaly {
namespace {

TEST(BetaBinomial, HandValues) {
  // BetaBinomial(2, 1, 1) is uniform on {0, 1, 2}.
  for (std::size_t k = 0; k <= 2; ++k) EXPECT_NEAR(beta_binomial_pmf(k, 2, 1.0, 1.0), 1.0 / 3.0, 1e-12);
  // n = 1: P(K = 0) = E[1 - U] = beta / (alpha + beta).
  EXPECT_NEAR(beta_binomial_pmf(0, 1, 5.0, 96.0), 96.0 / 101.0, 1e-12);
  EXPECT_EQ(beta_binomial_pmf(3, 2, 1.0, 1.0), 0.0);
  // Large alpha + beta: the binomial limit, Bin(10, 0.05) P(K = 0) = 0.95^10.
  EXPECT_NEAR(beta_binomial_pmf(0, 10, 5e6, 95e6), std::pow(0.95, 10), 1e-6);
}

TEST(BetaBinomial, PmfSumsToOneAndCdfReachesOne) {
  double s = 0.0;
  for (std::size_t k = 0; k <= 50; ++k) s += beta_binomial_pmf(k, 50, 5.0, 96.0);
  EXPECT_NEAR(s, 1.0, 1e-12);
  EXPECT_EQ(beta_binomial_cdf(50, 50, 5.0, 96.0), 1.0);
  EXPECT_NEAR(beta_binomial_cdf(49, 50, 5.0, 96.0), 1.0 - beta_binomial_pmf(50, 50, 5.0, 96.0), 1e-12);  // 50-term sum
}

TEST(ExceedanceTest, ThresholdRankCoversTheQuantileInExpectation) {
  EXPECT_EQ(threshold_rank(100, 0.95), 96u);  // E[F(x_(96))] = 96 / 101 = 0.9505
  EXPECT_EQ(threshold_rank(100, 0.5), 51u);
  EXPECT_EQ(threshold_rank(10, 0.999), 10u);  // clamped
}

TEST(ExceedanceTest, ConfidenceIsTheCdfBelowTheCountAndRisesWithIt) {
  EXPECT_EQ(exceedance_confidence(0, 50, 100, 0.95), 0.0);
  double previous = 0.0;
  for (std::size_t k = 1; k <= 50; ++k) {
    const double c = exceedance_confidence(k, 50, 100, 0.95);
    EXPECT_NEAR(c, beta_binomial_cdf(k - 1, 50, 5.0, 96.0), 1e-15);
    // Strictly rising until it saturates at 1 in double precision.
    if (previous < 1.0 - 1e-12) {
      EXPECT_GT(c, previous) << k;
    }
    EXPECT_GE(c, previous) << k;
    previous = c;
  }
  EXPECT_EQ(critical_exceedances(20, 100, 0.95, 0.95), 4u);
  EXPECT_EQ(critical_exceedances(50, 100, 0.95, 0.95), 7u);
  EXPECT_EQ(critical_exceedances(1, 100, 0.95, 0.99), 2u);  // none reaches: window + 1
}

// The claim the detector rests on: whatever the healthy distribution, K ~ BetaBinomial(W, N-j+1, j).
void expect_exceedances_follow_beta_binomial(bool exponential) {
  const std::size_t n = 100, w = 20, trials = 20000;
  test::Rng rng(exponential ? 11 : 12);
  auto draw = [&] { return exponential ? -std::log(1.0 - rng.uniform()) : rng.normal(); };
  std::vector<std::size_t> histogram(w + 1, 0);
  std::vector<double> baseline(n);
  for (std::size_t t = 0; t < trials; ++t) {
    for (double& x : baseline) x = draw();
    std::sort(baseline.begin(), baseline.end());
    const double tau = baseline[threshold_rank(n, 0.95) - 1];
    std::size_t k = 0;
    for (std::size_t i = 0; i < w; ++i) k += draw() > tau ? 1 : 0;
    ++histogram[k];
  }
  for (std::size_t k = 0; k <= 6; ++k) {
    const double p = beta_binomial_pmf(k, w, 5.0, 96.0);
    const double sd = std::sqrt(p * (1.0 - p) / trials);
    EXPECT_NEAR(static_cast<double>(histogram[k]) / trials, p, 4.0 * sd) << "k = " << k;
  }
}

TEST(ExceedanceTest, CountsFollowTheBetaBinomialForGaussianData) { expect_exceedances_follow_beta_binomial(false); }
TEST(ExceedanceTest, CountsFollowTheBetaBinomialForExponentialData) { expect_exceedances_follow_beta_binomial(true); }

}  // namespace
}  // namespace phm::anomaly

namespace phm::anomaly {
namespace {

// The series-level law: C_H(k) is a distribution function of the maximum window count, deterministic and
// cached; it needs more exceedances than the per-decision test at the same level, and fewer for a shorter
// horizon (H = 1 is the single decision, whose law is the exact beta-binomial).
TEST(SeriesLevel, IsADeterministicCachedDistributionFunctionBetweenTheOneDecisionLawAndLongerHorizons) {
  const SeriesLevelKey k600{50, 100, 600, 20000, 0.95, 7};
  const auto a = series_level_confidence(k600);
  const auto b = series_level_confidence(k600);
  EXPECT_EQ(a.get(), b.get()) << "cached";
  ASSERT_EQ(a->size(), 52u);
  EXPECT_EQ((*a)[0], 0.0);
  EXPECT_EQ((*a)[51], 1.0);
  for (std::size_t k = 1; k < a->size(); ++k) EXPECT_GE((*a)[k], (*a)[k - 1]) << k;
  SeriesLevelKey other_seed = k600;
  other_seed.seed = 8;
  const auto c = series_level_confidence(other_seed);
  for (std::size_t k = 0; k < a->size(); ++k) EXPECT_NEAR((*a)[k], (*c)[k], 0.01) << "Monte Carlo error at " << k;

  // H = 1: one window, K ~ BetaBinomial(50, 5, 96) exactly; Monte Carlo within 4 standard errors.
  const auto one = series_level_confidence({50, 100, 1, 20000, 0.95, 7});
  for (std::size_t k = 1; k <= 20; ++k) {
    const double exact = exceedance_confidence(k, 50, 100, 0.95);
    EXPECT_NEAR((*one)[k], exact, 4.0 * std::sqrt(exact * (1.0 - exact) / 20000.0) + 1e-12) << k;
  }
  const auto h100 = series_level_confidence({50, 100, 100, 20000, 0.95, 7});
  for (std::size_t k = 1; k <= 50; ++k) {
    EXPECT_LE((*h100)[k], (*one)[k] + 0.01) << k;
    EXPECT_LE((*a)[k], (*h100)[k] + 0.01) << k;
  }
  auto critical = [](const std::vector<double>& t, double level) {
    std::size_t k = 0;
    while (k < t.size() && t[k] < level) ++k;
    return k;
  };
  EXPECT_EQ(critical(*one, 0.95), critical_exceedances(50, 100, 0.95, 0.95));
  EXPECT_GT(critical(*a, 0.95), critical(*one, 0.95) + 2);
}

}  // namespace
}  // namespace phm::anomaly
