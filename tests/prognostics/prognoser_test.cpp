// Prognoser on synthetic Eq. 24 features with known parameters and seeded noise (tests/prognostics/
// synthetic_series.hpp; reference curve a = 5, b = 2e-5 /h², c = 0.2, d = 0.008 /h, threshold 24 → true
// end of life 526.2 h; one sample every 0.75 h): convergence, calibration of the 5–95 % interval, ordered
// percentiles, kill-and-restart equivalence, rejection of bad samples, initialisation with a history.
#include "phm/prognostics/prognoser.hpp"
#include "phm/prognostics/metrics.hpp"

#include "f64_base64.hpp"  // services/prognostics/core/src (internal)
#include "prognoser_v1.hpp"
#include "synthetic_series.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

namespace phm::prognostics {
namespace {

constexpr double kThreshold = 24.0;

PrognoserConfig test_config() {
  PrognoserConfig cfg;  // defaults: N = 100, 500 particles, seed 42
  cfg.with_threshold(kThreshold);
  cfg.repeated_time = RepeatedTimePolicy::kReject;  // the strict policy; the default is tested below
  return cfg;
}

// Every field of the outputs, for exact comparison.
struct Output {
  StepResult step;
  RulEstimate rul;
};

void expect_identical(const Output& x, const Output& y, std::size_t k) {
  SCOPED_TRACE(testing::Message() << "sample " << k);
  EXPECT_EQ(x.step.accepted, y.step.accepted);
  EXPECT_EQ(x.step.filter_active, y.step.filter_active);
  EXPECT_EQ(x.step.feature_estimate, y.step.feature_estimate);
  EXPECT_EQ(x.step.effective_sample_size, y.step.effective_sample_size);
  EXPECT_EQ(x.step.resampled, y.step.resampled);
  EXPECT_EQ(x.rul.valid, y.rul.valid);
  EXPECT_EQ(x.rul.rul_p05_h, y.rul.rul_p05_h);
  EXPECT_EQ(x.rul.rul_p50_h, y.rul.rul_p50_h);
  EXPECT_EQ(x.rul.rul_p95_h, y.rul.rul_p95_h);
  EXPECT_EQ(x.rul.eol_p50_h, y.rul.eol_p50_h);
  EXPECT_EQ(x.rul.a, y.rul.a);
  EXPECT_EQ(x.rul.b, y.rul.b);
  EXPECT_EQ(x.rul.c, y.rul.c);
  EXPECT_EQ(x.rul.d, y.rul.d);
  EXPECT_EQ(x.rul.noise_std, y.rul.noise_std);
  EXPECT_EQ(x.rul.feature_estimate, y.rul.feature_estimate);
}

TEST(Prognoser, ConvergesToTheTrueFeatureAndNoiseLevel) {
  const test::TrueCurve curve;
  const double sigma = 0.1;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const std::vector<FeatureSample> s = test::make_series(curve, seed, sigma, 520.0);
    Prognoser p(test_config());
    for (std::size_t k = 0; k < s.size(); ++k) {
      const StepResult r = p.observe(s[k].flight_hours, s[k].feature);
      ASSERT_TRUE(r.accepted);
      EXPECT_EQ(r.filter_active, k + 1 >= p.config().min_fit_points);
      const double t = s[k].flight_hours;
      if (t < 100.0) continue;  // after the window is full and the first 75 h of filtering
      const double truth = curve(t);
      // Tracking error of the filtered feature: within 2.5 σ at every sample.
      EXPECT_NEAR(r.feature_estimate, truth, 2.5 * sigma);
      // The tuned Eq. 24 curve passes through the truth at the newest sample.
      EXPECT_NEAR(p.model().value_at_h(t), truth, 2.5 * sigma);
    }
    const RulEstimate e = p.predict();
    EXPECT_GT(e.noise_std, 0.7 * sigma);
    EXPECT_LT(e.noise_std, 1.4 * sigma);
    EXPECT_GE(e.b, 0.0);
    EXPECT_GE(e.c, 0.0);
    EXPECT_GE(e.d, 0.0);
  }
}

// Predictions every 30 h (40 samples) from t ≥ 300 h to the end of life, over 10 seeds.
struct Campaign {
  int inside = 0;
  int total = 0;
  int unordered = 0;
  int invalid = 0;
  double mean_ra = 0.0;
  double min_cra = 1.0;
};

Campaign run_campaign(double sigma, test::Noise noise, const test::TrueCurve& curve = test::TrueCurve{},
                      double t_first_h = 300.0, std::uint64_t seeds = 10) {
  const double t_eol = curve.time_to(kThreshold);
  Campaign c;
  double ra_sum = 0.0;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const std::vector<FeatureSample> s = test::make_series(curve, seed, sigma, t_eol - 1.0, 0.75, noise);
    Prognoser p(test_config());
    std::vector<RulPrediction> preds;
    for (std::size_t k = 0; k < s.size(); ++k) {
      p.observe(s[k].flight_hours, s[k].feature);
      if (s[k].flight_hours < t_first_h || k % 40 != 0) continue;
      const RulEstimate r = p.predict();
      preds.push_back(RulPrediction{r.prediction_time_h, r.rul_p05_h, r.rul_p50_h, r.rul_p95_h, r.valid});
      if (!r.valid) ++c.invalid;
      if (!(r.rul_p05_h <= r.rul_p50_h && r.rul_p50_h <= r.rul_p95_h)) ++c.unordered;
      EXPECT_EQ(r.eol_p50_h, r.prediction_time_h + r.rul_p50_h);
    }
    const GroundTruth truth{preds.front().t_h, t_eol};
    const IntervalCoverage cov = interval_coverage(preds, truth);
    c.inside += static_cast<int>(cov.inside);
    c.total += static_cast<int>(cov.total + cov.skipped_invalid);
    const AccuracySeries acc = accuracy_series(preds, truth);
    ra_sum += acc.mean_ra;
    c.min_cra = std::min(c.min_cra, acc.cra);
  }
  c.mean_ra = ra_sum / static_cast<double>(seeds);
  if (std::getenv("PHM_PROGNOSTICS_VERBOSE") != nullptr)
    std::printf("campaign sigma=%.2f inside=%d/%d invalid=%d mean_ra=%.3f min_cra=%.3f\n", sigma, c.inside, c.total,
                c.invalid, c.mean_ra, c.min_cra);
  return c;
}

TEST(Prognoser, TrueEndOfLifeFallsInsideThe5To95PercentIntervalOverSeeds) {
  // σ = 0.3 Gaussian (1.6 % of the rise to the threshold): measured 75 of 80 predictions inside (94 %),
  // all valid, mean RA 0.75. A 90 % interval should cover about 90 %; we require at least 80 %.
  const Campaign c = run_campaign(0.3, test::Noise::kGaussian);
  EXPECT_EQ(c.total, 80);
  EXPECT_EQ(c.invalid, 0);
  EXPECT_EQ(c.unordered, 0);
  EXPECT_GE(c.inside, 64) << c.inside << "/" << c.total;
  EXPECT_GT(c.mean_ra, 0.65);
}

TEST(Prognoser, HeavyTailedNoiseKeepsTheIntervalCalibratedAndAccuracyImprovesWithLessNoise) {
  // Student-t(3) noise scaled to σ = 0.3: measured 74/80 inside, mean RA 0.76.
  const Campaign heavy = run_campaign(0.3, test::Noise::kStudentT3);
  EXPECT_EQ(heavy.unordered, 0);
  EXPECT_GE(heavy.inside, 64) << heavy.inside << "/" << heavy.total;
  // σ = 0.1: measured 72/80 inside, mean RA 0.87, lowest CRA 0.84 (paper §6.2: mean RA 0.87 on its data).
  const Campaign low = run_campaign(0.1, test::Noise::kGaussian);
  EXPECT_GE(low.inside, 64) << low.inside << "/" << low.total;
  EXPECT_GT(low.mean_ra, 0.8);
  EXPECT_GT(low.mean_ra, heavy.mean_ra);
}

TEST(Prognoser, IntervalStaysCalibratedOnCurvesTheDefaultsWereNotTunedOn) {
  // Pure exponential (b = 0, c = 1, d = 0.004 /h, EOL 736 h) from t = 400 h, and a fast degradation
  // (b = 1e-4 /h², c = 0.5, d = 0.012 /h, EOL 265 h, cf. the paper's 315 h case) from t = 150 h; σ = 0.3,
  // 5 seeds each. Measured 54/55 and 19/20 inside, mean RA 0.83 and 0.82.
  test::TrueCurve exponential;
  exponential.b = 0.0;
  exponential.c = 1.0;
  exponential.d = 0.004;
  const Campaign e = run_campaign(0.3, test::Noise::kGaussian, exponential, 400.0, 5);
  EXPECT_EQ(e.unordered, 0);
  EXPECT_GE(e.inside, (e.total * 8) / 10) << e.inside << "/" << e.total;
  test::TrueCurve fast;
  fast.b = 1e-4;
  fast.c = 0.5;
  fast.d = 0.012;
  const Campaign f = run_campaign(0.3, test::Noise::kGaussian, fast, 150.0, 5);
  EXPECT_EQ(f.unordered, 0);
  EXPECT_GE(f.inside, (f.total * 8) / 10) << f.inside << "/" << f.total;
}

// Multiplicative noise (the spread in proportion to the value, as fv's on our plant): y = c·e^{d t}·e^{σ ν},
// c = 1e-4, d = 0.03 /h, σ = 0.2, threshold 0.0234 (true end of life 181.8 h), a sample every 0.75 h,
// predictions every 15 samples from 60 h on, 5 seeds. The log scale makes the noise additive and of constant
// variance; the linear scale sees noise growing with the feature. Measured (PHM_PROGNOSTICS_VERBOSE=1):
// log 46/55 inside, mean RA 0.855; linear 41/55, mean RA 0.587. Required: log at least as accurate as
// linear, its interval covering >= 80 %, no invalid estimate.
struct MultiplicativeCampaign {
  int inside = 0, total = 0, invalid = 0;
  double mean_ra = 0.0;
};
MultiplicativeCampaign run_multiplicative(FeatureScale scale) {
  constexpr double c0 = 1e-4, d = 0.03, sigma = 0.2, threshold = 0.0234;
  const double t_eol = std::log(threshold / c0) / d;
  MultiplicativeCampaign out;
  double ra_sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    auto normal = [&rng] {
      const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
      const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    };
    PrognoserConfig cfg;
    cfg.with_threshold(threshold);
    cfg.scale = scale;
    cfg.min_noise_std = scale == FeatureScale::kLog ? 1e-6 : 1e-9;
    Prognoser p(cfg);
    std::vector<RulPrediction> preds;
    std::size_t k = 0;
    for (double t = 0.0; t < t_eol - 1.0; t += 0.75, ++k) {
      p.observe(t, c0 * std::exp(d * t + sigma * normal()));
      if (t < 60.0 || k % 15 != 0) continue;
      const RulEstimate r = p.predict();
      preds.push_back(RulPrediction{r.prediction_time_h, r.rul_p05_h, r.rul_p50_h, r.rul_p95_h, r.valid});
    }
    const GroundTruth truth{preds.front().t_h, t_eol};
    const IntervalCoverage cov = interval_coverage(preds, truth);
    out.inside += static_cast<int>(cov.inside);
    out.total += static_cast<int>(cov.total + cov.skipped_invalid);
    out.invalid += static_cast<int>(cov.skipped_invalid);
    ra_sum += accuracy_series(preds, truth).mean_ra;
  }
  out.mean_ra = ra_sum / 5.0;
  if (std::getenv("PHM_PROGNOSTICS_VERBOSE") != nullptr)
    std::printf("multiplicative scale=%s inside=%d/%d invalid=%d mean_ra=%.3f\n",
                scale == FeatureScale::kLog ? "log" : "linear", out.inside, out.total, out.invalid, out.mean_ra);
  return out;
}

TEST(Prognoser, LogScaleHandlesMultiplicativeNoise) {
  const MultiplicativeCampaign log = run_multiplicative(FeatureScale::kLog);
  const MultiplicativeCampaign lin = run_multiplicative(FeatureScale::kLinear);
  EXPECT_GE(log.inside, (log.total * 8) / 10) << log.inside << "/" << log.total;
  EXPECT_EQ(log.invalid, 0);
  EXPECT_GE(log.mean_ra, lin.mean_ra);
  // The published feature estimate and threshold are in feature units, not in the model's log scale.
  PrognoserConfig cfg;
  cfg.with_threshold(0.0234);
  cfg.scale = FeatureScale::kLog;
  Prognoser p(cfg);
  StepResult st;
  for (int i = 0; i < 40; ++i) st = p.observe(i * 0.75, 1e-3);
  EXPECT_NEAR(st.feature_estimate, 1e-3, 1e-6);
  EXPECT_EQ(p.predict().threshold, 0.0234);
  // A zero or negative feature is taken at log_floor, not refused; NaN still is.
  EXPECT_TRUE(p.observe(31.0, 0.0).accepted);
  EXPECT_FALSE(p.observe(32.0, std::numeric_limits<double>::quiet_NaN()).accepted);
}

TEST(Prognoser, OneOutlierDoesNotInflateTheNoiseScaleOrDerailTheFeatureEstimate) {
  const test::TrueCurve curve;
  const double sigma = 0.1;
  std::vector<FeatureSample> s = test::make_series(curve, 4, sigma, 400.0);
  s[s.size() - 50].feature += 20.0 * sigma;  // one 20σ sample, 50 samples before the end (inside the window)
  Prognoser p(test_config());
  for (const FeatureSample& x : s) p.observe(x.flight_hours, x.feature);
  const RulEstimate e = p.predict();
  EXPECT_GT(e.noise_std, 0.7 * sigma);
  EXPECT_LT(e.noise_std, 1.4 * sigma);  // the RMS of the residuals would be about 2.2 σ
  EXPECT_NEAR(e.feature_estimate, curve(s.back().flight_hours), 2.5 * sigma);
  EXPECT_TRUE(e.valid);
  EXPECT_LE(e.rul_p05_h, e.rul_p50_h);
  EXPECT_LE(e.rul_p50_h, e.rul_p95_h);
}

TEST(Prognoser, KillAndRestartContinuesTheSameSequenceBitForBit) {
  const test::TrueCurve curve;
  const std::vector<FeatureSample> s = test::make_series(curve, 3, 0.3, 520.0);
  const auto run = [&](std::size_t restart_every) {
    std::vector<Output> out;
    Prognoser p(test_config());
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (restart_every > 0 && k > 0 && k % restart_every == 0) {
        const std::string saved = p.serialize();  // "kill": only the persisted text survives
        auto restored = Prognoser::deserialize(saved);
        EXPECT_TRUE(restored.has_value()) << restored.error;
        if (!restored) return out;
        EXPECT_EQ(restored->serialize(), saved);
        p = std::move(*restored);
      }
      Output o;
      o.step = p.observe(s[k].flight_hours, s[k].feature);
      if (s[k].flight_hours >= 280.0 && k % 4 == 0) o.rul = p.predict();
      out.push_back(o);
    }
    return out;
  };
  const std::vector<Output> undisturbed = run(0);
  const std::vector<Output> restarted = run(97);  // restarts before, during and after filter start-up
  ASSERT_EQ(undisturbed.size(), restarted.size());
  for (std::size_t k = 0; k < undisturbed.size(); ++k) expect_identical(undisturbed[k], restarted[k], k);
  EXPECT_TRUE(undisturbed[undisturbed.size() - 1 - (undisturbed.size() - 1) % 4].rul.valid);
}

TEST(Prognoser, BadSamplesAreRejectedWithAReasonAndLeaveTheStateUnchanged) {
  const test::TrueCurve curve;
  const std::vector<FeatureSample> s = test::make_series(curve, 5, 0.3, 320.0);
  Prognoser p(test_config());
  for (const FeatureSample& x : s) ASSERT_TRUE(p.observe(x.flight_hours, x.feature).accepted);
  const std::string before = p.serialize();
  const RulEstimate rul_before = p.predict();
  const double t = s.back().flight_hours;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Bad {
    double t;
    double y;
    RejectReason reason;
  };
  for (const Bad& b :
       {Bad{nan, 10.0, RejectReason::kNonFiniteTime}, Bad{inf, 10.0, RejectReason::kNonFiniteTime},
        Bad{t + 1.0, nan, RejectReason::kNonFiniteFeature}, Bad{t + 1.0, -inf, RejectReason::kNonFiniteFeature},
        Bad{t - 0.75, 10.0, RejectReason::kTimeWentBackwards}, Bad{t, 10.0, RejectReason::kRepeatedTime},
        Bad{2e7, 10.0, RejectReason::kTimeOutOfRange}}) {
    const StepResult r = p.observe(b.t, b.y);
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.reason, b.reason) << to_string(r.reason);
    EXPECT_TRUE(r.filter_active);
    EXPECT_EQ(p.serialize(), before);
  }
  const RulEstimate rul_after = p.predict();
  EXPECT_EQ(rul_after.rul_p50_h, rul_before.rul_p50_h);
  EXPECT_EQ(rul_after.rul_p95_h, rul_before.rul_p95_h);
  // The next good sample is accepted as usual.
  EXPECT_TRUE(p.observe(t + 0.75, curve(t + 0.75)).accepted);
}

TEST(Prognoser, InitialiseWithHistoryEqualsObservingItSampleBySample) {
  const test::TrueCurve curve;
  const std::vector<FeatureSample> s = test::make_series(curve, 8, 0.3, 300.0);
  Prognoser streamed(test_config());
  for (const FeatureSample& x : s) streamed.observe(x.flight_hours, x.feature);

  std::vector<FeatureSample> history = s;
  history.insert(history.begin() + 10, FeatureSample{history[9].flight_hours, 1e9});  // repeated time: rejected
  Prognoser started(test_config());
  started.observe(1.0, 2.0);  // state from before is discarded by initialize
  const HistoryResult h = started.initialize(history);
  EXPECT_EQ(h.accepted, s.size());
  EXPECT_EQ(h.rejected, 1u);
  EXPECT_EQ(started.serialize(), streamed.serialize());
  EXPECT_TRUE(started.predict().valid);
}

TEST(Prognoser, TooFewPointsAndHealthyFeatureAreNotValidEstimates) {
  Prognoser p(test_config());
  EXPECT_EQ(p.predict().status, RulStatus::kTooFewPoints);
  for (int k = 0; k < 29; ++k) p.observe(0.75 * k, 5.0);
  EXPECT_FALSE(p.filter_active());
  EXPECT_FALSE(p.predict().valid);
  EXPECT_EQ(p.predict().status, RulStatus::kTooFewPoints);
  // A flat healthy feature (deterministic wobble, no trend): the threshold is never reached.
  for (int k = 29; k < 400; ++k) p.observe(0.75 * k, 5.0 + 0.1 * std::sin(0.7 * k));
  const RulEstimate e = p.predict();
  EXPECT_TRUE(p.filter_active());
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.status, RulStatus::kHorizonExceeded);
  EXPECT_NEAR(e.feature_estimate, 5.0, 0.1);
}

TEST(Prognoser, DeserializeRejectsCorruptState) {
  const test::TrueCurve curve;
  Prognoser p(test_config());
  for (const FeatureSample& x : test::make_series(curve, 2, 0.3, 100.0)) p.observe(x.flight_hours, x.feature);
  const std::string good = p.serialize();
  const auto broken = Prognoser::deserialize("{");
  EXPECT_FALSE(broken.has_value());
  EXPECT_FALSE(broken.error.empty());
  std::string wrong_format = good;
  wrong_format.replace(wrong_format.find("prognoser/2"), 11, "prognoser/9");
  EXPECT_FALSE(Prognoser::deserialize(wrong_format).has_value());
  nlohmann::json j = nlohmann::json::parse(good);
  j["particles"]["weight"] = j["window_y"];  // decodable, of the wrong length
  EXPECT_FALSE(Prognoser::deserialize(j.dump()).has_value());
  j = nlohmann::json::parse(good);
  std::string w = j["particles"]["weight"];
  j["particles"]["weight"] = w.substr(0, w.size() - 4);  // not whole doubles
  EXPECT_FALSE(Prognoser::deserialize(j.dump()).has_value());
  w[10] = '*';  // outside the alphabet
  j["particles"]["weight"] = w;
  EXPECT_FALSE(Prognoser::deserialize(j.dump()).has_value());
  j = nlohmann::json::parse(good);
  j["model"]["d"] = "-0x1p+0";
  EXPECT_FALSE(Prognoser::deserialize(j.dump()).has_value());
  j = nlohmann::json::parse(good);
  j["config"]["particle_count"] = 3;
  EXPECT_FALSE(Prognoser::deserialize(j.dump()).has_value());
  EXPECT_TRUE(Prognoser::deserialize(good).has_value());
}

// Format /1 wrote the arrays as hex-float strings: still read, to the same state.
TEST(Prognoser, ReadsFormatOne) {
  const test::TrueCurve curve;
  Prognoser p(test_config());
  for (const FeatureSample& x : test::make_series(curve, 2, 0.3, 100.0)) p.observe(x.flight_hours, x.feature);
  const nlohmann::json j = test::as_prognoser_format_v1(p.to_json());
  const auto v1 = Prognoser::deserialize(j.dump());
  ASSERT_TRUE(v1.has_value()) << v1.error;
  EXPECT_EQ(v1->serialize(), p.serialize());
}

TEST(F64Base64, RoundTripsEveryDoubleExactly) {
  const double special[] = {0.0,
                            -0.0,
                            1.0,
                            -2.5,
                            1e-310,
                            1.7976931348623157e308,
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::nan(""),
                            0x1.fffffffffffffp-1};
  for (std::size_t n = 0; n <= std::size(special); ++n) {
    const std::string text = detail::encode_f64(special, n);
    EXPECT_EQ(text.size(), (8 * n + 2) / 3 * 4);
    const auto back = detail::decode_f64(text);
    ASSERT_TRUE(back.has_value());
    ASSERT_EQ(back->size(), n);
    for (std::size_t i = 0; i < n; ++i)
      EXPECT_EQ(std::bit_cast<std::uint64_t>((*back)[i]), std::bit_cast<std::uint64_t>(special[i]));
  }
  EXPECT_EQ(detail::encode_f64(special + 2, 1), "AAAAAAAA8D8=");  // 1.0 = 0x3FF0000000000000, little-endian
  EXPECT_FALSE(detail::decode_f64("AAAAAAAA8D8").has_value());    // not a multiple of 4
  EXPECT_FALSE(detail::decode_f64("AAAA").has_value());           // 3 bytes: not whole doubles
  EXPECT_FALSE(detail::decode_f64("AAAAAAAA8D8!").has_value());   // outside the alphabet
  EXPECT_FALSE(detail::decode_f64("AA=AAAAA8D8=").has_value());   // padding inside
}

}  // namespace
}  // namespace phm::prognostics

namespace phm::prognostics {
namespace {

// The service default: the post-flight check of a mission and the pre-flight check of the next share
// the operating time; the second is another measurement of the same state.
TEST(Prognoser, SameTimeSampleIsASecondMeasurementOfTheSameState) {
  const test::TrueCurve curve;
  const std::vector<FeatureSample> s = test::make_series(curve, 8, 0.3, 300.0);
  PrognoserConfig cfg;
  cfg.with_threshold(kThreshold);
  ASSERT_EQ(cfg.repeated_time, RepeatedTimePolicy::kMeasurementUpdate);
  Prognoser p(cfg);
  for (const FeatureSample& x : s) ASSERT_TRUE(p.observe(x.flight_hours, x.feature).accepted);
  const double level_before = p.filter().level_mean();
  const std::size_t accepted = p.accepted_count();
  const double t = s.back().flight_hours;
  const StepResult r = p.observe(t, curve(t) + 0.5);  // a higher reading at the same time
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(p.accepted_count(), accepted + 1);
  // No propagation: the particles did not move; the weights moved the estimate towards the reading.
  EXPECT_GT(p.filter().level_mean(), level_before);
  EXPECT_TRUE(p.predict().valid);
  // Going backwards is still refused.
  EXPECT_EQ(p.observe(t - 0.75, 1.0).reason, RejectReason::kTimeWentBackwards);
  // And the state still round-trips exactly.
  const auto q = Prognoser::deserialize(p.serialize());
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->serialize(), p.serialize());
}

}  // namespace
}  // namespace phm::prognostics
