// refinement_test.cpp: the Newton frequency refinement (estimate_fundamental) against the previous
// Brent refinement (estimate_fundamental_brent) and against the known frequency of analytic signals.
#include "phm/feature/features.hpp"
#include "phm/feature/symmetrical_components.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "signals.hpp"

namespace phm::feature {
namespace {

using test::sequence_set;
constexpr double kFs = 10000.0;
constexpr std::size_t kN = 5000;
constexpr double kBin = 2.0 * std::numbers::pi / static_cast<double>(kN);

double omega_of(double f_hz) { return 2.0 * std::numbers::pi * f_hz / kFs; }

void add_noise(test::ThreePhase& s, double sigma, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (auto* ph : {&s.a, &s.b, &s.c}) {
    for (float& v : *ph) v += static_cast<float>(noise(rng));
  }
}

struct Case {
  double f_hz, offset;
  std::complex<double> pos, neg;
  Refinement expected;
};
// Non-integer cycles, few cycles with an offset, the plant's 63.7 Hz, a high frequency; and a 25 %
// negative sequence, which biases the coarse space-vector estimate to where the energy is not
// concave, so that Brent's method decides (Newton's only runs where E is concave).
const Case kCases[] = {{33.7, 0.0, std::polar(10.0, 1.0), std::polar(0.5, -2.0), Refinement::kNewton},
                       {2.6, 0.7, std::polar(4.0, 0.3), std::polar(0.4, 2.5), Refinement::kNewton},
                       {63.7, 0.0, std::polar(8.0, -0.4), std::polar(0.2, 0.9), Refinement::kNewton},
                       {417.3, -1.5, std::polar(1.0, 2.0), std::polar(0.01, 0.0), Refinement::kNewton},
                       {63.7, 0.0, std::polar(8.0, -0.4), std::polar(2.0, 0.9), Refinement::kBrent}};

TEST(NewtonRefinement, FindsTheFrequencyOfACleanSignalFarBelowBrentsTolerance) {
  // Without noise (only the float rounding of the samples) the least-squares frequency is the true
  // one to about 1e-9 of a bin; Brent stops within 1e-6 of a bin.
  for (const Case& c : kCases) {
    const auto s = sequence_set(kN, kFs, c.f_hz, c.pos, c.neg, c.offset);
    const FundamentalFit fit = estimate_fundamental(s.a, s.b, s.c, 1.0);
    ASSERT_EQ(fit.status, SequenceStatus::kOk) << c.f_hz;
    EXPECT_EQ(fit.refinement, c.expected) << c.f_hz;
    if (c.expected != Refinement::kNewton) continue;
    EXPECT_LE(fit.passes, 6) << c.f_hz;
    EXPECT_NEAR(fit.omega_rad_per_sample, omega_of(c.f_hz), 1e-7 * kBin) << c.f_hz;
  }
}

TEST(NewtonRefinement, AgreesWithBrentOnNoisySignals) {
  // With noise the optimum moves away from the true frequency; both refinements must find the same
  // optimum: within Brent's tolerance (1e-6 bin) in frequency, and the phasors within what that
  // frequency difference moves them.
  uint64_t seed = 1;
  for (const Case& c : kCases) {
    for (double sigma : {0.01, 0.2}) {
      auto s = sequence_set(kN, kFs, c.f_hz, c.pos, c.neg, c.offset);
      add_noise(s, sigma * std::abs(c.pos), seed++);
      const FundamentalFit n = estimate_fundamental(s.a, s.b, s.c, 1.0);
      const FundamentalFit b = estimate_fundamental_brent(s.a, s.b, s.c, 1.0);
      ASSERT_EQ(n.status, SequenceStatus::kOk);
      ASSERT_EQ(b.status, SequenceStatus::kOk);
      EXPECT_EQ(n.refinement, c.expected) << c.f_hz << " " << sigma;
      EXPECT_EQ(n.forward_rotation, b.forward_rotation);
      EXPECT_NEAR(n.omega_rad_per_sample, b.omega_rad_per_sample, 2e-6 * kBin) << c.f_hz << " " << sigma;
      for (int p = 0; p < 3; ++p) {
        EXPECT_LT(std::abs(n.phasors[p] - b.phasors[p]), 1e-5 * std::abs(b.phasors[p])) << c.f_hz << " " << p;
      }
    }
  }
}

TEST(NewtonRefinement, FeaturesEqualThoseOfTheBrentReference) {
  auto i = sequence_set(kN, kFs, 63.7, std::polar(8.0, 0.2), std::polar(0.3, 1.1));
  auto v = sequence_set(kN, kFs, 63.7, std::polar(60.0, 0.5), std::polar(1.5, -0.3));
  add_noise(i, 0.05, 7);
  add_noise(v, 0.2, 8);
  WindowView w = test::view_of(i, kFs);
  w.v_a = v.a;
  w.v_b = v.b;
  w.v_c = v.c;
  FeatureOptions reference;
  reference.refinement = Refinement::kBrent;
  const Features fn = compute_features(w, FeatureOptions{});
  const Features fb = compute_features(w, reference);
  for (std::string_view name : kFeatureNames) {
    const double a = *feature_value(fn, name), b = *feature_value(fb, name);
    if (std::isnan(b)) {
      EXPECT_TRUE(std::isnan(a)) << name;
      continue;
    }
    EXPECT_NEAR(a, b, 1e-5 * std::abs(b) + 1e-12) << name;
  }
}

TEST(NewtonRefinement, PhasorFitEqualsTheNormalEquations) {
  // The closed-form Gram matrix of fit_phasors against the accumulated one of the reference, at a
  // frequency that is not the signal's (the fit must be the least-squares one at any frequency).
  auto s = sequence_set(kN, kFs, 47.3, std::polar(5.0, 0.4), std::polar(0.7, -1.0), 0.3);
  add_noise(s, 0.1, 3);
  for (double f : {47.3, 47.31, 2.0, 1234.5}) {
    const auto x = fit_phasors(s.a, s.b, s.c, omega_of(f));
    const auto r = fit_phasors_reference(s.a, s.b, s.c, omega_of(f));
    for (int p = 0; p < 3; ++p) EXPECT_LT(std::abs(x[p] - r[p]), 1e-9 * (1.0 + std::abs(r[p]))) << f << " " << p;
  }
}

TEST(NewtonRefinement, WindowLengthsNotAMultipleOfTheBlockOrTheLanes) {
  // The projections run in blocks of 64 samples and four lanes; every remainder must count.
  for (std::size_t n : {std::size_t{67}, std::size_t{1001}, std::size_t{4099}}) {
    auto s = sequence_set(n, kFs, 523.0, std::polar(3.0, 0.1), std::polar(0.2, 0.5), 0.1);
    add_noise(s, 0.01, n);
    const FundamentalFit a = estimate_fundamental(s.a, s.b, s.c, 1.0);
    const FundamentalFit b = estimate_fundamental_brent(s.a, s.b, s.c, 1.0);
    ASSERT_EQ(a.status, SequenceStatus::kOk) << n;
    const double bin = 2.0 * std::numbers::pi / static_cast<double>(n);
    EXPECT_NEAR(a.omega_rad_per_sample, b.omega_rad_per_sample, 2e-6 * bin) << n;
    for (int p = 0; p < 3; ++p) EXPECT_LT(std::abs(a.phasors[p] - b.phasors[p]), 1e-5 * std::abs(b.phasors[p])) << n;
  }
}

}  // namespace
}  // namespace phm::feature
