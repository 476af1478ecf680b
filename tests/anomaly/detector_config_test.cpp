// detector_config_test.cpp: every configuration rejection reason and the JSON form.
#include "phm/anomaly/detector_config.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

#include "phm/anomaly/detector_factory.hpp"

namespace phm::anomaly {
namespace {

DetectorConfig pf() {
  DetectorConfig c;
  c.kind = DetectorKind::kParticleFilter;
  return c;
}

ConfigErrorReason reason_of(const DetectorConfig& c) {
  const auto e = validate(c);
  EXPECT_TRUE(e.has_value());
  if (!e) return ConfigErrorReason::kJson;
  EXPECT_FALSE(e->message.empty());
  return e->reason;
}

TEST(DetectorConfig, DefaultsOfBothKindsAreValid) {
  EXPECT_FALSE(validate(DetectorConfig{}).has_value());
  EXPECT_FALSE(validate(pf()).has_value());
}

TEST(DetectorConfig, EveryBadValueHasItsReason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DetectorConfig c;
  c.baseline_size = 9;
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kBaselineSize);
  c = {};
  c.confidence_level = 1.0;
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kConfidenceLevel);
  c.confidence_level = nan;
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kConfidenceLevel);
  c = {};
  c.window_size = 0;
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kWindowSize);
  c = {};
  c.threshold_quantile = 0.0;
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kThresholdQuantile);
  c.threshold_quantile = 0.995;  // ceil(0.995 * 101) = 101 > 100: no such order statistic
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kThresholdQuantile);
  c = {};
  c.window_size = 1;
  c.confidence_level = 0.99;  // one exceedance in one value: confidence 96/101 at most
  EXPECT_EQ(reason_of(c), ConfigErrorReason::kUndetectable);

  DetectorConfig p = pf();
  p.particle_count = 5;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kParticleCount);
  p = pf();
  p.map = CubicMap{0.0, 1.0, -1.0, 0.0};  // not monotone over w_f in [0.3, 1]
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kMap);
  p.map = CubicMap{nan, 0.0, -30.0, 36.0};
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kMap);
  p = pf();
  p.measurement_noise_scale = 0.0;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kNoise);
  p = pf();
  p.student_t_dof = -1.0;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kNoise);
  p = pf();
  p.process_noise_std = -0.1;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kNoise);
  p = pf();
  p.p_fault_to_healthy = 1.5;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kProbability);
  p = pf();
  p.p_healthy_to_fault = 0.0;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kProbability);
  p = pf();
  p.max_fault_ratio = 1.2;
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kFaultRatio);
  p = pf();
  p.onset_max_fault_ratio = 0.8;  // above max_fault_ratio 0.7
  EXPECT_EQ(reason_of(p), ConfigErrorReason::kFaultRatio);
}

TEST(DetectorConfig, JsonRoundTripsEveryField) {
  DetectorConfig c = pf();
  c.baseline_size = 77;
  c.confidence_level = 0.9;
  c.window_size = 33;
  c.threshold_quantile = 0.9;
  c.tail = Tail::kLower;
  c.particle_count = 321;
  c.map = CubicMap{0.1, -0.2, -25.0, 31.0};
  c.calibrate_from_baseline = false;
  c.measurement_noise_scale = 0.7;
  c.student_t_dof = 3.0;
  c.p_healthy_to_fault = 0.02;
  c.p_fault_to_healthy = 0.03;
  c.onset_max_fault_ratio = 0.05;
  c.process_noise_std = 0.02;
  c.max_fault_ratio = 0.6;
  c.seed = UINT64_MAX;
  const auto back = detector_config_from_json(nlohmann::json::parse(to_json(c).dump()));
  ASSERT_TRUE(back.ok()) << back.error;
  EXPECT_EQ(*back.value, c);
}

TEST(DetectorConfig, JsonErrorsAreReasons) {
  using nlohmann::json;
  EXPECT_TRUE(detector_config_from_json(json::object()).ok());  // all defaults
  for (const char* bad :
       {R"([])", R"({"kind":"neural"})", R"({"kind":3})", R"({"window":20})", R"({"baseline_size":-5})",
        R"({"baseline_size":12.5})", R"({"confidence_level":"high"})", R"({"tail":"both"})", R"({"map":{"a":1,"e":2}})",
        R"({"map":[1,2,3,4]})", R"({"calibrate_from_baseline":1})", R"({"baseline_size":5})"}) {
    const auto r = detector_config_from_json(json::parse(bad));
    EXPECT_FALSE(r.ok()) << bad;
    EXPECT_FALSE(r.error.empty()) << bad;
  }
}

TEST(DetectorFactory, BuildsTheConfiguredKindAndRejectsBadConfig) {
  auto d = make_detector(DetectorConfig{});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ((*d.value)->kind(), DetectorKind::kDataDriven);
  auto p = make_detector(pf());
  ASSERT_TRUE(p.ok());
  EXPECT_EQ((*p.value)->kind(), DetectorKind::kParticleFilter);
  DetectorConfig bad;
  bad.window_size = 0;
  const auto r = make_detector(bad);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("window_size"), std::string::npos);
}

TEST(DetectorFactory, DeserializeDispatchesOnKindAndRejectsGarbage) {
  for (const DetectorConfig& c : {DetectorConfig{}, pf()}) {
    auto d = make_detector(c);
    ASSERT_TRUE(d.ok());
    const auto back = deserialize_detector((*d.value)->serialize());
    ASSERT_TRUE(back.ok()) << back.error;
    EXPECT_EQ((*back.value)->kind(), c.kind);
    EXPECT_EQ((*back.value)->serialize(), (*d.value)->serialize());
  }
  for (const char* bad : {"", "null", "{}", R"({"kind":"x"})", R"({"kind":"data"})", R"({"kind":"pf","version":1})"}) {
    EXPECT_FALSE(deserialize_detector(bad).ok()) << bad;
  }
}

}  // namespace
}  // namespace phm::anomaly

namespace phm::anomaly {
namespace {

// Untrusted feature values at the edges of double: confidence stays in [0, 1], the state stays finite
// (it still serialises and restores), for both detectors.
TEST(Detectors, ExtremeFiniteFeaturesKeepTheStateFiniteAndRestorable) {
  const double big = std::numeric_limits<double>::max();
  const double values[] = {6.0, big, -big, 1e-308, 0.0, -0.0, 1e300, -1e300, 6.1, big, 5.9};
  for (DetectorKind kind : {DetectorKind::kDataDriven, DetectorKind::kParticleFilter}) {
    DetectorConfig c;
    c.kind = kind;
    c.baseline_size = 20;
    c.window_size = 10;
    c.particle_count = 50;
    auto made = make_detector(c);
    ASSERT_TRUE(made.ok()) << made.error;
    auto d = std::move(*made.value);
    for (int round = 0; round < 5; ++round) {
      for (double v : values) {
        const AnomalyResult r = d->observe(v, 1.0);
        EXPECT_GE(r.confidence, 0.0);
        EXPECT_LE(r.confidence, 1.0);
        const auto back = deserialize_detector(d->serialize());
        ASSERT_TRUE(back.ok()) << to_string(kind) << ": " << back.error;
        ASSERT_EQ((*back.value)->serialize(), d->serialize());
      }
    }
  }
}

}  // namespace
}  // namespace phm::anomaly
