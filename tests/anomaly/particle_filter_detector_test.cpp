// particle_filter_detector_test.cpp: §5.3 detector: calibration, filter invariants, error rates on seeded
// synthetic series with a known change point, bit-identical restarts including the RNG.
#include "phm/anomaly/particle_filter_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>

#include "error_rates.hpp"
#include "restart.hpp"

namespace phm::anomaly {
namespace {

DetectorConfig pf() {
  DetectorConfig c;
  c.kind = DetectorKind::kParticleFilter;
  return c;
}

ParticleFilterDetector make(const DetectorConfig& c = pf()) {
  auto d = ParticleFilterDetector::create(c);
  EXPECT_TRUE(d.ok()) << d.error;
  return std::move(*d.value);
}

TEST(ParticleFilterDetector, CalibratesOffsetAndNoiseScaleFromTheBaseline) {
  ParticleFilterDetector d = make();
  for (int k = 1; k <= 100; ++k) d.observe(static_cast<double>(k), 0.0);
  // Upper median of 1..100 is 51; the upper median of |x - 51| is 25 (see the header of the test file).
  EXPECT_DOUBLE_EQ(d.effective_map()(1.0), 51.0);
  EXPECT_DOUBLE_EQ(d.noise_scale(), 1.4826 * 25.0);
  EXPECT_EQ(d.effective_map().c, CubicMap{}.c);  // only the offset moves
  EXPECT_EQ(d.particles().size(), 500u);
}

TEST(ParticleFilterDetector, WithoutCalibrationItFiltersFromTheFirstSample) {
  DetectorConfig c = pf();
  c.calibrate_from_baseline = false;
  ParticleFilterDetector d = make(c);
  EXPECT_EQ(d.particles().size(), 500u);
  const AnomalyResult r = d.observe(6.0, 0.0);
  EXPECT_TRUE(r.baseline_ready);
  EXPECT_EQ(d.noise_scale(), c.measurement_noise_scale);
}

TEST(ParticleFilterDetector, WeightsStayNormalisedAndConfidenceIsTheFaultMass) {
  test::SeriesSpec spec;
  spec.shape = test::FaultShape::kStep;
  spec.change_index = 150;
  spec.step_fault_ratio = 0.2;
  const auto x = test::make_series(spec, 4);
  ParticleFilterDetector d = make();
  const double uniform = 1.0 / 500.0;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < x.feature.size(); ++i) {
    const AnomalyResult r = d.observe(x.feature[i], x.flight_hours[i]);
    if (i < 100) continue;  // baseline (i = 99 completes it and starts the filter)
    double sum = 0.0, fault = 0.0;
    bool resampled = true;  // systematic resampling leaves every weight at exactly 1 / N
    for (const auto& p : d.particles()) {
      sum += p.weight;
      resampled = resampled && p.weight == uniform;
      if (p.mode == ParticleFilterDetector::Mode::kTurnToTurn) {
        EXPECT_GE(p.fault_ratio, 0.0);
        EXPECT_LE(p.fault_ratio, 0.7);
        fault += p.weight;
      } else {
        EXPECT_EQ(p.fault_ratio, 0.0);
      }
    }
    ASSERT_NEAR(sum, 1.0, 1e-9) << i;
    if (!resampled) {  // the published confidence is the fault mass of the updated weights
      EXPECT_NEAR(r.confidence, fault, 1e-12) << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50u);
  // After 250 samples at W_f = 0.2 the fault is declared and its ratio is tracked.
  EXPECT_TRUE(d.last_result().detected);
  EXPECT_NEAR(d.fault_ratio_estimate(), 0.2, 0.05);
}

// Healthy series (noise law matched to the filter's Student-t; see anomaly.md for the caveat): measured
// per-series false-alarm rate 0.050 over 200 series (binomial sd 0.015), per-decision 0.0004.
TEST(ParticleFilterDetector, HealthyFalseAlarmRatesStayWithinTheirBounds) {
  const DetectorConfig c = pf();
  const auto h = test::healthy_stats(c, 200, c.baseline_size + c.window_size - 1 + 300, 1);
  EXPECT_LE(h.per_decision_type1, 1.0 - c.confidence_level);
  EXPECT_LE(h.per_series_false_alarm, 0.10);  // 0.05 measured + ~3 sd
}

// Step W_f = 0.1: measured false alarm before the step 0.01, never missed, delay mean 2.6, max 6.
TEST(ParticleFilterDetector, DetectsAStepWithinABoundedDelay) {
  const auto s = test::step_stats(pf(), 200, 0.1, 100000);
  EXPECT_EQ(s.missed, 0.0);
  EXPECT_LE(s.false_alarm_before_change, 0.05);
  EXPECT_LE(s.mean_delay, 4.0);
  EXPECT_LE(s.max_delay, 12u);
}

// Exponential growth: measured early 0.08, never missed by W_f 0.2, mean W_f at detection 0.026.
TEST(ParticleFilterDetector, DetectsExponentialGrowthEarly) {
  const auto g = test::growth_stats(pf(), 200, 200000);
  EXPECT_EQ(g.missed_by_0_2, 0.0);
  EXPECT_LE(g.mean_wf_at_detection, 0.04);
  EXPECT_LE(g.early, 0.15);
}

TEST(ParticleFilterDetector, RestartAnywhereContinuesBitIdenticallyIncludingTheRng) {
  test::SeriesSpec spec;
  spec.shape = test::FaultShape::kExponential;
  spec.change_index = 100;
  spec.length = 400;
  const auto x = test::make_series(spec, 77);
  for (std::size_t cut : {0u, 50u, 100u, 101u, 180u, 300u}) {
    test::expect_restart_is_invisible(pf(), x, cut);
  }
  DetectorConfig raw = pf();
  raw.calibrate_from_baseline = false;
  test::expect_restart_is_invisible(raw, x, 42);
}

TEST(ParticleFilterDetector, TheRngStateIsPartOfTheState) {
  // Two filters with the same history but different seeds diverge: the random stream matters, so a
  // restore that reseeded instead of restoring the stream would not be bit-identical.
  DetectorConfig a = pf(), b = pf();
  b.seed = a.seed + 1;
  ParticleFilterDetector da = make(a), db = make(b);
  test::SeriesSpec spec;
  const auto x = test::make_series(spec, 5);
  for (std::size_t i = 0; i < 150; ++i) {
    da.observe(x.feature[i], 0.0);
    db.observe(x.feature[i], 0.0);
  }
  EXPECT_NE(da.last_result().confidence, db.last_result().confidence);
  const auto j = nlohmann::json::parse(da.serialize());
  EXPECT_TRUE(j.at("rng").is_string());
  auto tampered = j;
  tampered["rng"] = "not a generator state";
  EXPECT_FALSE(ParticleFilterDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["particles"]["weight"].erase(0);
  EXPECT_FALSE(ParticleFilterDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["particles"]["mode"][0] = 7;
  EXPECT_FALSE(ParticleFilterDetector::deserialize(tampered.dump()).ok());
  tampered = j;
  tampered["noise_scale"] = -1.0;
  EXPECT_FALSE(ParticleFilterDetector::deserialize(tampered.dump()).ok());
}

TEST(ParticleFilterDetector, NonFiniteFeatureIsIgnoredAndChangesNothing) {
  ParticleFilterDetector d = make();
  for (int i = 0; i < 120; ++i) d.observe(6.0 + 0.01 * i, 0.0);
  const std::string before = d.serialize();
  EXPECT_FALSE(d.observe(std::nan(""), 1.0).sample_used);
  EXPECT_EQ(d.serialize(), before);
}

}  // namespace
}  // namespace phm::anomaly
