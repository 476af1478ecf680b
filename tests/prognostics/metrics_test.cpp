// §6.2 metrics against hand-computed cases. Ground truth t_D = 100 h, t_EOL = 300 h.
#include "phm/prognostics/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace phm::prognostics {
namespace {

const GroundTruth kTruth{100.0, 300.0};

// t, p05, p50, p95, valid. True RULs: 200, 150, 100, 80 (invalid), 50.
std::vector<RulPrediction> predictions() {
  return {
      {50.0, 200.0, 250.0, 300.0, true},   // before t_D: ignored
      {100.0, 150.0, 180.0, 210.0, true},  // RA 0.9, λ 0,    interval contains 200
      {150.0, 100.0, 165.0, 140.0, true},  // RA 0.9, λ 0.25, interval [100, 140] misses 150
      {200.0, 80.0, 90.0, 120.0, true},    // RA 0.9, λ 0.5,  contains 100
      {220.0, 0.0, 500.0, 500.0, false},   // invalid: skipped and counted
      {250.0, 30.0, 40.0, 50.0, true},     // RA 0.8, λ 0.75, contains 50 (closed interval)
      {300.0, 0.0, 0.0, 0.0, true},        // at t_EOL: RUL* = 0, ignored
  };
}

TEST(Metrics, RelativeAccuracyIsNormalisedByTheTrueRul) {
  EXPECT_DOUBLE_EQ(relative_accuracy(100.0, 80.0), 0.8);  // Eq. 26
  EXPECT_DOUBLE_EQ(relative_accuracy(100.0, 130.0), 0.7);
  EXPECT_DOUBLE_EQ(relative_accuracy(50.0, 150.0), -1.0);  // RA is not clipped at 0
  EXPECT_TRUE(std::isnan(relative_accuracy(0.0, 10.0)));
  EXPECT_TRUE(std::isnan(relative_accuracy(-5.0, 10.0)));
  EXPECT_TRUE(std::isnan(relative_accuracy(100.0, std::nan(""))));
}

TEST(Metrics, CumulativeRelativeAccuracyWeightsEachRa) {
  const std::vector<double> ra{0.5, 1.0};
  const std::vector<double> w{1.0, 3.0};
  EXPECT_DOUBLE_EQ(cumulative_relative_accuracy(ra, w), 0.875);  // Eq. 27: (0.5 + 3) / 4
  EXPECT_TRUE(std::isnan(cumulative_relative_accuracy(ra, std::vector<double>{1.0})));
  EXPECT_TRUE(std::isnan(cumulative_relative_accuracy(ra, std::vector<double>{0.0, 0.0})));
}

TEST(Metrics, AccuracySeriesUsesLambdaWeightsAndSkipsInvalidPredictions) {
  const AccuracySeries a = accuracy_series(predictions(), kTruth);
  ASSERT_EQ(a.points.size(), 4u);
  EXPECT_EQ(a.skipped_invalid, 1u);
  EXPECT_DOUBLE_EQ(a.points[1].lambda, 0.25);
  EXPECT_DOUBLE_EQ(a.points[1].rul_true_h, 150.0);
  EXPECT_DOUBLE_EQ(a.points[3].ra, 0.8);
  EXPECT_NEAR(a.mean_ra, 0.875, 1e-15);  // (0.9 + 0.9 + 0.9 + 0.8) / 4
  EXPECT_NEAR(a.cra, 0.85, 1e-15);       // (0·0.9 + 0.25·0.9 + 0.5·0.9 + 0.75·0.8) / 1.5
}

TEST(Metrics, AlphaLambdaUsesTheLatestPredictionAtOrBeforeTLambda) {
  const std::vector<RulPrediction> p = predictions();
  const AlphaLambdaPoint half = alpha_lambda(p, kTruth, 0.2, 0.5);
  EXPECT_DOUBLE_EQ(half.t_lambda_h, 200.0);
  EXPECT_TRUE(half.has_prediction);
  EXPECT_DOUBLE_EQ(half.lower_h, 80.0);
  EXPECT_DOUBLE_EQ(half.upper_h, 120.0);
  EXPECT_TRUE(half.inside);                                           // 90 in [80, 120]
  const AlphaLambdaPoint at_220 = alpha_lambda(p, kTruth, 0.2, 0.6);  // t_λ = 220: the invalid one is skipped
  EXPECT_DOUBLE_EQ(at_220.prediction_t_h, 200.0);
  EXPECT_TRUE(alpha_lambda(p, kTruth, 0.2, 0.75).inside);           // 40 in [40, 60]
  EXPECT_FALSE(alpha_lambda(p, kTruth, 0.1, 0.75).inside);          // 40 not in [45, 55]
  EXPECT_FALSE(alpha_lambda(p, kTruth, 0.1, -0.1).has_prediction);  // before t_D
}

TEST(Metrics, PrognosticHorizonIsTheStartOfTheTrailingRunInsideTheBounds) {
  const std::vector<RulPrediction> p = predictions();
  // Saxena's constant band ±α·t_EOL = ±15 h: errors 20, 15, 10, 10 → first inside from t = 150.
  const PrognosticHorizon eol = prognostic_horizon(p, kTruth, 0.05, HorizonBand::kAlphaTimesEol);
  EXPECT_TRUE(eol.reached);
  EXPECT_DOUBLE_EQ(eol.t_h, 150.0);
  EXPECT_DOUBLE_EQ(eol.horizon_h, 150.0);
  // Cone ±α·RUL*: with α = 0.2 all four are inside (20 ≤ 40, 15 ≤ 30, 10 ≤ 20, 10 ≤ 10).
  const PrognosticHorizon cone = prognostic_horizon(p, kTruth, 0.2, HorizonBand::kAlphaTimesTrueRul);
  EXPECT_TRUE(cone.reached);
  EXPECT_DOUBLE_EQ(cone.horizon_h, 200.0);
  // α = 0.15: the last prediction (error 10 > 7.5) is outside, so there is no horizon.
  const PrognosticHorizon none = prognostic_horizon(p, kTruth, 0.15, HorizonBand::kAlphaTimesTrueRul);
  EXPECT_FALSE(none.reached);
  EXPECT_DOUBLE_EQ(none.horizon_h, 0.0);
}

TEST(Metrics, IntervalCoverageCountsTrueRulInsideP05P95) {
  const IntervalCoverage c = interval_coverage(predictions(), kTruth);
  EXPECT_EQ(c.total, 4u);
  EXPECT_EQ(c.inside, 3u);
  EXPECT_EQ(c.skipped_invalid, 1u);
  EXPECT_DOUBLE_EQ(c.fraction, 0.75);
  EXPECT_TRUE(std::isnan(interval_coverage({}, kTruth).fraction));
}

}  // namespace
}  // namespace phm::prognostics
