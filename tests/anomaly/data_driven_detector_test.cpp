// data_driven_detector_test.cpp: §5.2 detector: threshold, decisions, error rates on seeded synthetic
// series with a known change point, and bit-identical restarts.
#include "phm/anomaly/data_driven_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>

#include "error_rates.hpp"
#include "phm/anomaly/exceedance_test.hpp"
#include "restart.hpp"

namespace phm::anomaly {
namespace {

DataDrivenDetector make(const DetectorConfig& c = {}) {
  auto d = DataDrivenDetector::create(c);
  EXPECT_TRUE(d.ok()) << d.error;
  return std::move(*d.value);
}

std::vector<double> shuffled_1_to_100() {
  std::vector<double> v(100);
  std::iota(v.begin(), v.end(), 1.0);
  test::Rng rng(3);
  for (std::size_t i = v.size() - 1; i > 0; --i) {
    std::swap(v[i], v[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i + 1))]);
  }
  return v;
}

TEST(DataDrivenDetector, ThresholdIsTheOrderStatisticCoveringTheQuantile) {
  DataDrivenDetector d = make();
  for (double x : shuffled_1_to_100()) {
    EXPECT_FALSE(d.threshold().has_value());
    d.observe(x, 0.0);
  }
  ASSERT_TRUE(d.threshold().has_value());
  EXPECT_EQ(*d.threshold(), 96.0);  // j = ceil(0.95 * 101) = 96
  DetectorConfig lower;
  lower.tail = Tail::kLower;
  DataDrivenDetector l = make(lower);
  for (double x : shuffled_1_to_100()) l.observe(x, 0.0);
  EXPECT_EQ(*l.threshold(), 5.0);
}

TEST(DataDrivenDetector, NoConfidenceUntilBaselineAndFirstWindowAreComplete) {
  DetectorConfig c;
  c.window_size = 10;
  DataDrivenDetector d = make(c);
  for (double x : shuffled_1_to_100()) {
    const AnomalyResult r = d.observe(x, 1.0);
    EXPECT_EQ(r.confidence, 0.0);
    EXPECT_TRUE(r.sample_used);
  }
  EXPECT_TRUE(d.last_result().baseline_ready);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(d.observe(1000.0, 2.0).confidence, 0.0);
  // The 10th value completes the window: 10 of 10 above the threshold.
  const AnomalyResult r = d.observe(1000.0, 2.5);
  EXPECT_EQ(r.confidence, exceedance_confidence(10, 10, 100, 0.95));
  EXPECT_TRUE(r.detected);
  EXPECT_EQ(r.detection_flight_hours, 2.5);
}

TEST(DataDrivenDetector, ConfidenceCountsExceedancesInTheSlidingWindow) {
  DetectorConfig c;
  c.window_size = 10;
  c.confidence_level = 0.999;
  DataDrivenDetector d = make(c);
  for (double x : shuffled_1_to_100()) d.observe(x, 0.0);
  // 3 values above 96 then 7 below: k = 3.
  for (double x : {97.0, 98.0, 200.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 96.0}) d.observe(x, 0.0);
  EXPECT_EQ(d.exceedances(), 3u);  // 96 is not above the threshold 96
  EXPECT_EQ(d.last_result().confidence, exceedance_confidence(3, 10, 100, 0.95));
  d.observe(1.0, 0.0);  // 97 leaves the window
  EXPECT_EQ(d.exceedances(), 2u);
  EXPECT_EQ(d.last_result().confidence, exceedance_confidence(2, 10, 100, 0.95));
}

TEST(DataDrivenDetector, BaselineIsFrozenOnceComplete) {
  DataDrivenDetector d = make();
  for (double x : shuffled_1_to_100()) d.observe(x, 0.0);
  for (int i = 0; i < 500; ++i) d.observe(1e6, 0.0);
  EXPECT_EQ(*d.threshold(), 96.0);
}

TEST(DataDrivenDetector, DetectionIsLatchedWithItsFirstFlightHours) {
  DetectorConfig c;
  c.window_size = 10;
  DataDrivenDetector d = make(c);
  for (double x : shuffled_1_to_100()) d.observe(x, 0.0);
  AnomalyResult r;
  for (int i = 0; i < 10; ++i) r = d.observe(500.0, 10.0 + i);
  ASSERT_TRUE(r.detected);
  const double at = r.detection_flight_hours;
  for (int i = 0; i < 50; ++i) r = d.observe(1.0, 30.0 + i);
  EXPECT_LT(r.confidence, c.confidence_level);
  EXPECT_TRUE(r.detected);
  EXPECT_EQ(r.detection_flight_hours, at);
}

TEST(DataDrivenDetector, NonFiniteFeatureIsIgnoredAndChangesNothing) {
  DataDrivenDetector d = make();
  for (int i = 0; i < 50; ++i) d.observe(i, 0.0);
  const std::string before = d.serialize();
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const AnomalyResult r = d.observe(bad, 1.0);
    EXPECT_FALSE(r.sample_used);
  }
  EXPECT_EQ(d.serialize(), before);
}

// Type I: each decision is an exact test at 1 - confidence_level (here conf(k_crit = 7) = 0.967, so the
// per-decision rate is at most 0.033 whatever the noise law). Measured on 200 seeded healthy series with
// 300 decisions each: 0.0288. Over a series the decisions are correlated through the shared baseline and
// the overlapping windows; measured per-series false-alarm rate 0.26 (binomial sd 0.031 over 200 series).
TEST(DataDrivenDetector, HealthyFalseAlarmRatesStayWithinTheirBounds) {
  const DetectorConfig c;
  const auto h = test::healthy_stats(c, 200, c.baseline_size + c.window_size - 1 + 300, 1);
  EXPECT_EQ(h.decisions, 60000u);
  EXPECT_LE(h.per_decision_type1, 1.0 - exceedance_confidence(7, 50, 100, 0.95));
  EXPECT_LE(h.per_series_false_alarm, 0.35);  // 0.26 measured + ~3 sd
}

// With decision_horizon = 300 the level is that of the whole series: the same 200 healthy series of 300
// decisions (an independent simulation with Gaussian features, not the detector's uniform Monte Carlo)
// must false-alarm at most 5 % + 3 binomial sd (0.015).
TEST(DataDrivenDetector, SeriesLevelBoundsTheFalseAlarmRateOfAWholeHealthySeries) {
  DetectorConfig c;
  c.decision_horizon = 300;
  const auto h = test::healthy_stats(c, 200, c.baseline_size + c.window_size - 1 + 300, 1);
  EXPECT_EQ(h.decisions, 60000u);
  EXPECT_LE(h.per_series_false_alarm, 0.05 + 3.0 * std::sqrt(0.05 * 0.95 / 200.0));
  // A step still gets detected, later than at the per-decision level.
  const auto s = test::step_stats(c, 200, 0.1, 100000);
  EXPECT_EQ(s.missed, 0.0);
  EXPECT_LE(s.false_alarm_before_change, 0.05);
}

// A step of W_f = 0.1 (3 A, about 3 noise standard deviations) 100 samples after the baseline. Measured
// over 200 series: false alarm before the step 0.10, never missed, delay mean 4.7, max 21 samples.
TEST(DataDrivenDetector, DetectsAStepWithinABoundedDelay) {
  const auto s = test::step_stats(DetectorConfig{}, 200, 0.1, 100000);
  EXPECT_EQ(s.missed, 0.0);
  EXPECT_LE(s.false_alarm_before_change, 0.15);  // ~ 100/300 of the healthy per-series rate + 2 sd
  EXPECT_LE(s.mean_delay, 7.0);
  EXPECT_LE(s.max_delay, 30u);  // 7 exceedances are needed; k_crit / P(exceed) ~ 8 on average
}

// Exponential growth (Eq. 7) from W_f 1e-3 at 1 % to 3 % per sample: detected before W_f = 0.2 in every
// series; measured mean W_f at detection 0.038, early (W_f < 0.01) 0.22.
TEST(DataDrivenDetector, DetectsExponentialGrowthEarly) {
  const auto g = test::growth_stats(DetectorConfig{}, 200, 200000);
  EXPECT_EQ(g.missed_by_0_2, 0.0);
  EXPECT_LE(g.mean_wf_at_detection, 0.06);
  EXPECT_LE(g.early, 0.30);
}

TEST(DataDrivenDetector, LowerTailDetectsAFallingFeature) {
  DetectorConfig c;
  c.tail = Tail::kLower;
  DataDrivenDetector d = make(c);
  test::Rng rng(8);
  for (int i = 0; i < 100; ++i) d.observe(20.0 + rng.normal(), 0.0);
  AnomalyResult r;
  for (int i = 0; i < 60 && !r.detected; ++i) {
    r = d.observe(20.0 + rng.normal(), 1.0);  // healthy: no detection
    EXPECT_FALSE(r.detected) << i;
  }
  for (int i = 0; i < 60 && !r.detected; ++i) r = d.observe(15.0 + rng.normal(), 2.0);  // falls 5 sigma
  EXPECT_TRUE(r.detected);
  EXPECT_EQ(r.detection_flight_hours, 2.0);
  DataDrivenDetector upper = make();  // the upper-tail detector ignores the same fall
  test::Rng rng2(8);
  for (int i = 0; i < 100; ++i) upper.observe(20.0 + rng2.normal(), 0.0);
  for (int i = 0; i < 100; ++i) r = upper.observe(15.0 + rng2.normal(), 2.0);
  EXPECT_FALSE(r.detected);
  EXPECT_EQ(r.confidence, 0.0);
}

// The premise of §5.2, made explicit: a fault already present while the baseline is built raises the
// threshold with it, and the same level is then not detected. The baseline is never updated afterwards.
TEST(DataDrivenDetector, AFaultInsideTheBaselineIsNotDetected) {
  test::SeriesSpec spec;
  spec.shape = test::FaultShape::kStep;
  spec.change_index = 0;  // W_f = 0.1 from the first sample
  spec.length = 400;
  const auto x = test::make_series(spec, 21);
  DataDrivenDetector d = make();
  AnomalyResult r;
  std::size_t flagged = 0;
  for (std::size_t i = 0; i < x.feature.size(); ++i) {
    r = d.observe(x.feature[i], x.flight_hours[i]);
    flagged += r.confidence >= 0.95 ? 1 : 0;
  }
  EXPECT_LT(flagged, 20u);  // only chance-level decisions (per-decision rate <= 3.3 % of 251)
}

TEST(DataDrivenDetector, RestartAnywhereContinuesBitIdentically) {
  test::SeriesSpec spec;
  spec.shape = test::FaultShape::kExponential;
  spec.change_index = 100;
  spec.length = 500;
  const auto x = test::make_series(spec, 99);
  for (std::size_t cut : {0u, 1u, 57u, 100u, 101u, 130u, 160u, 400u, 499u}) {
    test::expect_restart_is_invisible(DetectorConfig{}, x, cut);
  }
}

TEST(DataDrivenDetector, CorruptedStateIsRejected) {
  DataDrivenDetector d = make();
  for (double x : shuffled_1_to_100()) d.observe(x, 0.0);
  d.observe(3.0, 0.0);
  auto j = nlohmann::json::parse(d.serialize());
  ASSERT_TRUE(DataDrivenDetector::deserialize(j.dump()).ok());
  auto tampered = j;
  tampered["threshold"] = 50.0;
  EXPECT_FALSE(DataDrivenDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["baseline"].push_back(1.0);
  EXPECT_FALSE(DataDrivenDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["recent"] = "x";
  EXPECT_FALSE(DataDrivenDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["kind"] = "pf";
  EXPECT_FALSE(DataDrivenDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["config"]["window_size"] = 0;
  EXPECT_FALSE(DataDrivenDetector::deserialize(tampered.dump()).ok());
  EXPECT_FALSE(DataDrivenDetector::deserialize("{\"version\":1}").ok());
}

}  // namespace
}  // namespace phm::anomaly
