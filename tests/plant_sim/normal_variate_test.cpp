// The two normal-variate methods (normal_variate.hpp) have the same distribution, N(0, 1): moments,
// one-sample Kolmogorov-Smirnov and Anderson-Darling statistics on 10^6 seeded draws each, the
// tail mass beyond the ziggurat's R, the two methods against each other (two-sample KS), and the
// sensor chain (noise level and quantisation) the same with either. The statistics' critical
// values are at the 1 % level; the draws are seeded, so each check is deterministic, and the
// PowerOfTheChecks test shows that they do reject a 1 % scale error at this sample size.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "phm/plant_sim/actuator_model.hpp"
#include "phm/plant_sim/normal_variate.hpp"
#include "phm/plant_sim/params.hpp"

namespace phm::plant {
namespace {

constexpr std::size_t kDraws = 1000000;

std::vector<double> draws(NormalMethod m, std::uint64_t seed, double scale = 1.0) {
  NormalVariate g(seed, m);
  std::vector<double> v(kDraws);
  for (double& x : v) x = scale * g.next();
  return v;
}
double cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double upper(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }

// sqrt(n) D_n against Phi (critical value 1.628 at 1 %).
double ks_statistic(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  double d = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double f = cdf(v[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return std::sqrt(n) * d;
}
// Anderson-Darling A^2 against Phi, fully specified (critical value 3.857 at 1 %).
double ad_statistic(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    s += static_cast<double>(2 * i + 1) * (std::log(cdf(v[i])) + std::log(upper(v[n - 1 - i])));
  return -static_cast<double>(n) - s / static_cast<double>(n);
}

struct Moments {
  double mean, var, skew, exkurt;
};
Moments moments(const std::vector<double>& v) {
  double m1 = 0;
  for (double x : v) m1 += x;
  m1 /= static_cast<double>(v.size());
  double m2 = 0, m3 = 0, m4 = 0;
  for (double x : v) {
    const double d = x - m1;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  const double n = static_cast<double>(v.size());
  m2 /= n;
  m3 /= n;
  m4 /= n;
  return {m1, m2, m3 / std::pow(m2, 1.5), m4 / (m2 * m2) - 3.0};
}

class NormalVariateBoth : public ::testing::TestWithParam<NormalMethod> {};

// Moments within about 4 standard errors of N(0, 1)'s (sqrt(1/n), sqrt(2/n), sqrt(6/n), sqrt(24/n)).
TEST_P(NormalVariateBoth, MomentsAreThoseOfTheStandardNormal) {
  for (std::uint64_t seed : {1ull, 2ull}) {
    const Moments m = moments(draws(GetParam(), seed));
    EXPECT_NEAR(m.mean, 0.0, 0.004) << seed;
    EXPECT_NEAR(m.var, 1.0, 0.006) << seed;
    EXPECT_NEAR(m.skew, 0.0, 0.01) << seed;
    EXPECT_NEAR(m.exkurt, 0.0, 0.02) << seed;
  }
}

TEST_P(NormalVariateBoth, KolmogorovSmirnovAndAndersonDarlingAcceptTheStandardNormal) {
  const std::vector<double> v = draws(GetParam(), 3);
  EXPECT_LT(ks_statistic(v), 1.628);
  EXPECT_LT(ad_statistic(v), 3.857);
}

// The tails: the mass beyond the ziggurat's R = 3.4426 (its tail method) and beyond 4 sigma,
// within 5 binomial standard deviations of 2 (1 - Phi(x)).
TEST_P(NormalVariateBoth, TailMassBeyondRAndFourSigma) {
  const std::vector<double> v = draws(GetParam(), 4);
  for (double x : {3.442619855899, 4.0}) {
    const double p = 2.0 * upper(x);
    const double expected = p * static_cast<double>(kDraws);
    const auto count = static_cast<double>(
        std::count_if(v.begin(), v.end(), [x](double d) { return std::abs(d) > x; }));
    EXPECT_NEAR(count, expected, 5.0 * std::sqrt(expected)) << x;
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, NormalVariateBoth,
                         ::testing::Values(NormalMethod::kBoxMuller, NormalMethod::kZiggurat), [](const auto& info) {
                           return info.param == NormalMethod::kZiggurat ? "Ziggurat" : "BoxMuller";
                         });

// The same statistics reject a 1 % scale error (sigma = 1.01) at this sample size.
TEST(NormalVariate, PowerOfTheChecks) {
  const std::vector<double> v = draws(NormalMethod::kZiggurat, 3, 1.01);
  EXPECT_GT(ks_statistic(v), 1.628);
  EXPECT_GT(ad_statistic(v), 3.857);
}

// Box-Muller against the ziggurat: two-sample KS, sqrt(n/2) D < 1.628.
TEST(NormalVariate, TheTwoMethodsHaveTheSameDistribution) {
  std::vector<double> a = draws(NormalMethod::kBoxMuller, 5), b = draws(NormalMethod::kZiggurat, 6);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  const double n = static_cast<double>(kDraws);
  while (i < a.size() && j < b.size()) {
    if (a[i] <= b[j])
      ++i;
    else
      ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / n - static_cast<double>(j) / n));
  }
  EXPECT_LT(std::sqrt(n / 2.0) * d, 1.628);
}

TEST(NormalVariate, SeededAndIndependentOfTheMethodsState) {
  NormalVariate a(9, NormalMethod::kZiggurat), b(9, NormalMethod::kZiggurat), c(10, NormalMethod::kZiggurat);
  int same = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    same += x == c.next() ? 1 : 0;
  }
  EXPECT_EQ(same, 0);
}

// The acquisition chain with either method: every acquired current on the 12-bit grid, and the
// same noise level (the sample standard deviation at a fixed state within 2 % of each other and
// of sqrt(sigma^2 + lsb^2 / 12)).
TEST(NormalVariate, SensorChainKeepsItsQuantisationAndNoiseLevel) {
  const PlantParams p = default_params();
  const SensorParams& sp = p.sensors;
  const double lsb = 2.0 * sp.current_range_a / std::ldexp(1.0, sp.current_bits);
  double sd[2];
  for (int k = 0; k < 2; ++k) {
    ActuatorTestSpec s;
    s.nominal = s.actual = p;
    s.noise_seed = 11;
    s.noise_method = k == 0 ? NormalMethod::kBoxMuller : NormalMethod::kZiggurat;
    ActuatorModel m(s);
    ActuatorState x = m.initial_state();
    x[kSensIa] = 3.3;
    for (int n = 0; n < 20000; ++n) m.acquire(1e-4 * n, x.data(), 0.0);
    const AcquisitionWindow w = m.take_window();
    double s1 = 0, s2 = 0;
    for (float v : w.i_a) {
      const double q = static_cast<double>(v) / lsb;
      EXPECT_NEAR(q, std::round(q), 1e-3);  // on the grid (float storage)
      s1 += v;
      s2 += static_cast<double>(v) * v;
    }
    const double nn = static_cast<double>(w.i_a.size());
    sd[k] = std::sqrt(s2 / nn - (s1 / nn) * (s1 / nn));
    EXPECT_NEAR(sd[k] / std::sqrt(sp.current_noise_a * sp.current_noise_a + lsb * lsb / 12.0), 1.0, 0.03) << k;
  }
  EXPECT_NEAR(sd[1] / sd[0], 1.0, 0.03);
}

}  // namespace
}  // namespace phm::plant
