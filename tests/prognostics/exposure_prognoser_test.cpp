// The exposure prognoser (exposure_prognoser.hpp): a filter in the flown thermal exposure, with futures
// drawn from the mission climatology. Truth here is the noise-free line ln W_f = z0 + r·E and the same
// futures the prognoser samples.
#include "phm/prognostics/exposure_prognoser.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <vector>

namespace phm::prognostics {
namespace {

// y = ln feature (no health map): the feature is the fault ratio itself; failure at W_f = 0.6.
PrognoserConfig log_config() {
  PrognoserConfig c;
  c.scale = FeatureScale::kLog;
  c.with_threshold(0.6);
  c.filter.particle_count = 400;
  c.filter.seed = 11;
  return c;
}

// A climate without spread: every mission is the same, so exposure grows in proportion to flight hours
// once the winding's start transient has passed.
ExposureConfig steady_climate() {
  ExposureConfig e;
  sequencer::MissionProfile& m = e.climate;
  m.takeoff_spread_h = m.landing_spread_h = m.cruise_spread_h = 0.0;
  m.takeoff_load_spread = m.cruise_load_spread = m.landing_load_spread = 0.0;
  m.ground_min_c = m.ground_max_c = 15.0;
  e.future_paths = 16;
  e.future_missions = 256;
  return e;
}

struct Series {
  std::vector<double> hours, exposure, feature;
};

// Checks every 1.5 h (one mission) with the exposure of the steady climate's missions: E_k from the same
// thermal model, y = z0 + r·E_k + σ·N(0, 1).
Series make_series(const ExposureConfig& e, double z0, double r, double sigma, std::size_t n, std::uint64_t seed) {
  Series s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  sequencer::MissionPlanner planner(5, e.climate);
  plant::ExposureClock clock;
  clock.winding_temp_c = e.initial_winding_temp_c;
  for (std::size_t k = 0; k < n; ++k) {
    s.hours.push_back(clock.operated_h);
    s.exposure.push_back(clock.exposure_h);
    s.feature.push_back(std::exp(z0 + r * clock.exposure_h + sigma * g(rng)));
    for (const sequencer::Segment& seg : planner.next().flight)
      clock.apply(e.params, e.law,
                  plant::FlightSegment{seg.duration_h, seg.ambient_start_c, seg.ambient_end_c, seg.load_fraction});
  }
  return s;
}

TEST(FutureExposure, ASteadyClimateGivesExposureInProportionToHours) {
  const ExposureConfig e = steady_climate();
  const FutureExposure f(e);
  ASSERT_EQ(f.paths(), 16u);
  const double rate = f.mean_exposure_per_hour();
  ASSERT_GT(rate, 0.0);
  // Identical missions: every future the same; far from the start transient, ΔE/Δh is the rate.
  for (std::size_t k = 0; k < f.paths(); ++k) EXPECT_DOUBLE_EQ(f.hours_to(k, 50.0), f.hours_to(0, 50.0));
  const double h1 = f.hours_to(0, 100.0 * rate), h2 = f.hours_to(0, 200.0 * rate);
  EXPECT_NEAR((h2 - h1) / 100.0, 1.0, 0.02);
  // Monotone, zero at zero, and extrapolated beyond the futures' end at their mean rate.
  EXPECT_EQ(f.hours_to(0, 0.0), 0.0);
  double last = 0.0;
  for (double x = 1.0; x < 2000.0 * rate; x *= 1.7) {
    const double h = f.hours_to(0, x);
    EXPECT_GT(h, last);
    last = h;
  }
  EXPECT_GT(f.hours_to(0, 1e6 * rate), 256 * 1.5);
}

TEST(FutureExposure, ASpreadClimateGivesDifferentFutures) {
  ExposureConfig e;  // the §5.1 distributions
  e.future_paths = 32;
  e.future_missions = 64;
  const FutureExposure f(e);
  double lo = 1e300, hi = 0.0;
  for (std::size_t k = 0; k < f.paths(); ++k) {
    lo = std::min(lo, f.hours_to(k, 40.0));
    hi = std::max(hi, f.hours_to(k, 40.0));
  }
  EXPECT_GT(hi / lo, 1.05);
}

TEST(ExposurePrognoser, TheMedianConvergesToTheTrueRulAndTheBandHoldsIt) {
  const ExposureConfig e = steady_climate();
  auto future = std::make_shared<const FutureExposure>(e);
  const double z0 = std::log(0.02), sigma = 0.08;
  // r chosen so that the line reaches ln 0.6 after about 400 flight hours.
  const double rate_h = future->mean_exposure_per_hour();
  const double r = (std::log(0.6) - z0) / (400.0 * rate_h);
  const Series s = make_series(e, z0, r, sigma, 200, 3);
  ExposurePrognoser p(log_config(), e, future);
  int inside = 0, scored = 0;
  double last_ratio = 0.0;
  for (std::size_t k = 0; k < s.hours.size(); ++k) {
    const StepResult st = p.observe(s.hours[k], s.exposure[k], s.feature[k]);
    ASSERT_TRUE(st.accepted) << k;
    EXPECT_EQ(st.filter_active, k + 1 >= e.min_fit_points);
    if (!p.active()) continue;
    const RulEstimate est = p.predict();
    ASSERT_EQ(est.status, RulStatus::kOk) << k;
    const double need = (std::log(0.6) - (z0 + r * s.exposure[k])) / r;
    const double truth = future->hours_to(0, need);
    EXPECT_LE(est.rul_p05_h, est.rul_p50_h);
    EXPECT_LE(est.rul_p50_h, est.rul_p95_h);
    inside += est.rul_p05_h <= truth && truth <= est.rul_p95_h;
    ++scored;
    last_ratio = est.rul_p50_h / truth;
    EXPECT_DOUBLE_EQ(est.exposure_h, s.exposure[k]);
  }
  EXPECT_NEAR(last_ratio, 1.0, 0.1);
  EXPECT_GE(inside, scored * 8 / 10);
  const ExposureEstimate xe = p.exposure_estimate();
  EXPECT_NEAR(xe.rate_per_exposure_h / r, 1.0, 0.1);
}

TEST(ExposurePrognoser, ARestoredFilterContinuesBitForBit) {
  const ExposureConfig e = steady_climate();
  auto future = std::make_shared<const FutureExposure>(e);
  const double rate_h = future->mean_exposure_per_hour();
  const double z0 = std::log(0.02), r = (std::log(0.6) - z0) / (300.0 * rate_h);
  const Series s = make_series(e, z0, r, 0.1, 120, 8);
  for (std::size_t cut : {std::size_t{10}, std::size_t{60}}) {
    ExposurePrognoser a(log_config(), e, future);
    for (std::size_t k = 0; k < cut; ++k) a.observe(s.hours[k], s.exposure[k], s.feature[k]);
    auto b = ExposurePrognoser::deserialize(log_config(), e, future, a.serialize());
    ASSERT_TRUE(b) << b.error;
    for (std::size_t k = cut; k < s.hours.size(); ++k) {
      a.observe(s.hours[k], s.exposure[k], s.feature[k]);
      b->observe(s.hours[k], s.exposure[k], s.feature[k]);
      const RulEstimate x = a.predict(), y = b->predict();
      ASSERT_EQ(x.rul_p50_h, y.rul_p50_h) << k;
      ASSERT_EQ(x.rul_p05_h, y.rul_p05_h) << k;
      ASSERT_EQ(x.rul_p95_h, y.rul_p95_h) << k;
    }
    EXPECT_EQ(a.serialize(), b->serialize());
  }
}

TEST(ExposurePrognoser, ACorruptStateIsRefusedWithItsReason) {
  const ExposureConfig e = steady_climate();
  auto future = std::make_shared<const FutureExposure>(e);
  const auto other = ExposurePrognoser::deserialize(log_config(), e, future, "{\"format\": \"other\"}");
  EXPECT_FALSE(other);
  EXPECT_NE(other.error.find("format"), std::string::npos) << other.error;
  EXPECT_FALSE(ExposurePrognoser::deserialize(log_config(), e, future, "not json"));
  ExposurePrognoser a(log_config(), e, future);
  const Series s = make_series(e, std::log(0.02), 0.01, 0.1, 40, 2);
  for (std::size_t k = 0; k < s.hours.size(); ++k) a.observe(s.hours[k], s.exposure[k], s.feature[k]);
  PrognoserConfig fewer = log_config();
  fewer.filter.particle_count = 100;
  const auto mismatched = ExposurePrognoser::deserialize(fewer, e, future, a.serialize());
  EXPECT_FALSE(mismatched);
  EXPECT_NE(mismatched.error.find("particle count"), std::string::npos) << mismatched.error;
}

TEST(ExposurePrognoser, BadSamplesAreRefusedAndLeaveTheStateAlone) {
  const ExposureConfig e = steady_climate();
  auto future = std::make_shared<const FutureExposure>(e);
  ExposurePrognoser p(log_config(), e, future);
  const Series s = make_series(e, std::log(0.02), 0.01, 0.1, 40, 4);
  for (std::size_t k = 0; k < s.hours.size(); ++k)
    ASSERT_TRUE(p.observe(s.hours[k], s.exposure[k], s.feature[k]).accepted);
  const std::string before = p.serialize();
  const double t = s.hours.back() + 1.5, x = s.exposure.back();
  EXPECT_EQ(p.observe(t, x - 0.1, 0.05).reason, RejectReason::kBadExposure);  // exposure went back
  EXPECT_EQ(p.observe(t, NAN, 0.05).reason, RejectReason::kBadExposure);
  EXPECT_EQ(p.observe(t, -1.0, 0.05).reason, RejectReason::kBadExposure);
  EXPECT_EQ(p.observe(t, x + 1.0, NAN).reason, RejectReason::kNonFiniteFeature);
  EXPECT_EQ(p.observe(s.hours.back() - 1.0, x + 1.0, 0.05).reason, RejectReason::kTimeWentBackwards);
  EXPECT_EQ(p.observe(INFINITY, x + 1.0, 0.05).reason, RejectReason::kNonFiniteTime);
  EXPECT_EQ(p.serialize(), before);
}

TEST(ExposureConfig, UnknownKeysAndBadValuesAreNamed) {
  auto error_of = [](const char* text) { return parse_exposure_config(nlohmann::json::parse(text)).error; };
  EXPECT_EQ(error_of(R"({"alpha": 0.07})"), "exposure.alpha: unknown key");
  EXPECT_EQ(error_of(R"({"alpha_per_c": "hot"})"), "exposure.alpha_per_c: must be a number");
  EXPECT_NE(error_of(R"({"alpha_per_c": -0.1})").find("exposure.alpha_per_c"), std::string::npos);
  EXPECT_EQ(error_of(R"({"climate": {"ground_min": 3}})"), "exposure.climate.ground_min: unknown key");
  EXPECT_NE(error_of(R"({"climate": {"ground_min_c": 30, "ground_max_c": 10}})").find("ground_min_c"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"climate": {"cruise_load": 2}})").find("loads"), std::string::npos);
  EXPECT_EQ(error_of(R"({"thermal": {"mass": 1}})"), "exposure.thermal.mass: unknown key");
  EXPECT_NE(error_of(R"({"thermal": {"conductance_w_per_k": 0}})").find("conductance_w_per_k"), std::string::npos);
  EXPECT_NE(error_of(R"({"future_paths": 0})").find("future_paths"), std::string::npos);
  EXPECT_NE(error_of(R"({"min_fit_points": 80, "window_size": 50})").find("min_fit_points"), std::string::npos);
  EXPECT_NE(error_of(R"({"climate_file": "/nonexistent/climate.json"})").find("exposure.climate_file: cannot read"),
            std::string::npos);
}

TEST(ExposureConfig, AClimateFileIsAnotherClimate) {
  const std::string file = ::testing::TempDir() + "phm_exposure_climate.json";
  { std::ofstream(file) << R"({"description": "a hot base", "ground_min_c": 25, "ground_max_c": 45})"; }
  const auto hot = parse_exposure_config(
      nlohmann::json{{"climate_file", file}, {"future_paths", 8}, {"future_missions", 64}});
  ASSERT_TRUE(hot.value) << hot.error;
  EXPECT_EQ(hot.value->climate.ground_min_c, 25.0);
  EXPECT_EQ(hot.value->climate.ground_max_c, 45.0);
  ExposureConfig temperate;
  temperate.future_paths = 8;
  temperate.future_missions = 64;
  // The same fault needs fewer flight hours in the hot climate.
  EXPECT_LT(FutureExposure(*hot.value).hours_to(0, 100.0), FutureExposure(temperate).hours_to(0, 100.0));
  { std::ofstream(file) << R"({"ground_min_c": 25, "snow": true})"; }
  const auto bad = parse_exposure_config(nlohmann::json{{"climate_file", file}});
  EXPECT_NE(bad.error.find("snow: unknown key"), std::string::npos) << bad.error;
  std::remove(file.c_str());
}

TEST(ExposureConfig, TheJsonRoundTrips) {
  ExposureConfig c = steady_climate();
  c.law.alpha_per_c = 0.0520;
  c.rate_noise_per_sqrt_exposure = 0.013;
  const nlohmann::json j = exposure_config_to_json(c);
  const auto back = parse_exposure_config(j);
  ASSERT_TRUE(back.value) << back.error;
  EXPECT_EQ(exposure_config_to_json(*back.value), j);
}

TEST(ExposureSegments, ImpossibleSegmentsAreNamed) {
  using S = plant::ReportedSegment;
  const std::vector<S> good = {{0.1, 10, 0, 0.3, 1}, {1.1, -54, -54, 0.1, 1}};
  EXPECT_FALSE(check_segments(good));
  auto reason = [](S s) {
    const std::vector<S> v = {{0.1, 10, 0, 0.3, 1}, s};
    return check_segments(v).value_or("");
  };
  EXPECT_EQ(reason({-0.1, 0, 0, 0.2, 2}), "segment 1: duration not finite or negative");
  EXPECT_EQ(reason({NAN, 0, 0, 0.2, 2}), "segment 1: duration not finite or negative");
  EXPECT_EQ(reason({25.0, 0, 0, 0.2, 2}), "segment 1: duration over 24 h");
  EXPECT_EQ(reason({1.0, NAN, 0, 0.2, 2}), "segment 1: ambient not finite");
  EXPECT_EQ(reason({1.0, 0, 300, 0.2, 2}), "segment 1: ambient beyond ±100 °C");
  EXPECT_EQ(reason({1.0, 0, 0, 1.1, 2}), "segment 1: load not in [0, 1]");
  EXPECT_EQ(reason({1.0, 0, 0, -0.1, 2}), "segment 1: load not in [0, 1]");
}

}  // namespace
}  // namespace phm::prognostics

namespace phm::prognostics {
namespace {

// Every mission flown at one constant temperature (ground = cruise ambient, one load, the winding at its
// steady state): the exposure is flight hours times c = e^{α (T_w − T_ref)}, and the exposure model's RUL
// is that of the same filter run on flight hours (α = 0), with its rate settings expressed per hour
// (the prior median × c, the random walks × √c).
TEST(ExposurePrognoser, AtOneConstantTemperatureItIsTheSameFilterOnFlightHours) {
  ExposureConfig a;
  sequencer::MissionProfile& m = a.climate;
  m.takeoff_spread_h = m.landing_spread_h = m.cruise_spread_h = 0.0;
  m.takeoff_load = m.cruise_load = m.landing_load = 0.3;
  m.takeoff_load_spread = m.cruise_load_spread = m.landing_load_spread = 0.0;
  m.ground_min_c = m.ground_max_c = m.cruise_c = 5.0;
  a.future_paths = 8;
  a.future_missions = 128;
  a.initial_winding_temp_c = plant::segment_winding_temperature(a.params, 1e7, 5.0,
                                                                plant::phase_current_rms_for_load(a.params, 0.3), 5.0)
                                 .final_winding_temp_c;
  const double c = std::exp(a.law.alpha_per_c * (a.initial_winding_temp_c - a.law.reference_temp_c));
  ExposureConfig b = a;
  b.law.alpha_per_c = 0.0;
  b.rate_prior_median = a.rate_prior_median * c;
  b.rate_noise_per_sqrt_exposure = a.rate_noise_per_sqrt_exposure * std::sqrt(c);
  auto fa = std::make_shared<const FutureExposure>(a);
  auto fb = std::make_shared<const FutureExposure>(b);
  ASSERT_NEAR(fa->mean_exposure_per_hour(), c, 1e-9 * c);
  ASSERT_NEAR(fb->mean_exposure_per_hour(), 1.0, 1e-12);
  // The same feature series at the same flight hours; A sees E = c·h, B sees h.
  std::mt19937_64 rng(6);
  std::normal_distribution<double> g(0.0, 0.1);
  ExposurePrognoser pa(log_config(), a, fa), pb(log_config(), b, fb);
  int compared = 0;
  for (int k = 0; k < 150; ++k) {
    const double h = 1.5 * k;
    const double feature = std::exp(std::log(0.01) + 0.012 * h + g(rng));
    ASSERT_TRUE(pa.observe(h, c * h, feature).accepted);
    ASSERT_TRUE(pb.observe(h, h, feature).accepted);
    if (!pa.active()) continue;
    const RulEstimate ra = pa.predict(), rb = pb.predict();
    ASSERT_EQ(ra.status, rb.status) << k;
    EXPECT_NEAR(ra.rul_p50_h, rb.rul_p50_h, 1e-6 * rb.rul_p50_h + 1e-9) << k;
    EXPECT_NEAR(ra.rul_p05_h, rb.rul_p05_h, 1e-6 * rb.rul_p05_h + 1e-9) << k;
    EXPECT_NEAR(ra.rul_p95_h, rb.rul_p95_h, 1e-6 * rb.rul_p95_h + 1e-9) << k;
    EXPECT_NEAR(pa.exposure_estimate().rate_per_exposure_h * c, pb.exposure_estimate().rate_per_exposure_h,
                1e-6 * pb.exposure_estimate().rate_per_exposure_h);
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

}  // namespace
}  // namespace phm::prognostics
