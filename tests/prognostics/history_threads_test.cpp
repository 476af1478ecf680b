// Prognoser::initialize with two threads against the serial pass, bit for bit (prognoser_history.cpp),
// and VariateStream against the engine it stands for (variate_stream.hpp).
#include "phm/prognostics/prognoser.hpp"
#include "phm/prognostics/random.hpp"

#include "synthetic_series.hpp"
#include "variate_stream.hpp"  // services/prognostics/core/src (internal)

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace phm::prognostics {
namespace {

// Draws from `source` in a seeded mix of uniform01, single polar points and batches, recording every value.
template <class Source>
std::vector<double> draw_mix(Source& source, std::uint64_t mix_seed, int draws) {
  std::mt19937_64 mix(mix_seed);
  std::vector<double> out;
  NormalBatch batch(777);
  for (int i = 0; i < draws; ++i) {
    switch (mix() % 4) {
      case 0: out.push_back(source.uniform01()); break;
      case 1: {
        double u = 0.0;
        double v = 0.0;
        double s = 0.0;
        source.polar_pair(u, v, s);
        out.insert(out.end(), {u, v, s});
        break;
      }
      default: {
        Eigen::ArrayXd x(static_cast<Eigen::Index>(1 + mix() % 777));  // odd and even sizes
        batch.fill_from(source, x);
        out.insert(out.end(), x.data(), x.data() + x.size());
      }
    }
  }
  return out;
}

TEST(VariateStream, DrawsWhatTheEngineDrawsAndEndsInTheEngineState) {
  for (const std::uint64_t seed : {1ULL, 42ULL, 0x9e3779b97f4a7c15ULL}) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    std::mt19937_64 engine(seed);
    EngineVariates direct{engine};
    const std::vector<double> expected = draw_mix(direct, seed + 7, 400);

    for (const bool helper : {false, true}) {
      SCOPED_TRACE(helper ? "with a producing helper" : "reader alone");
      detail::VariateStream stream(std::mt19937_64(seed), 3);
      std::thread producer;
      if (helper) {
        producer = std::thread([&stream] {
          while (stream.wait_until_behind()) stream.produce_if_behind();
        });
      }
      const std::vector<double> got = draw_mix(stream.reader(), seed + 7, 400);
      const std::mt19937_64 after = stream.reader().engine();
      stream.close();
      if (producer.joinable()) producer.join();
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << "draw " << i;
      EXPECT_TRUE(after == engine);
    }
  }
}

TEST(VariateStream, ResetStartsOverFromTheGivenEngine) {
  detail::VariateStream stream(std::mt19937_64(5), 4);
  (void)draw_mix(stream.reader(), 3, 200);
  stream.reset(std::mt19937_64(6));
  std::mt19937_64 engine(6);
  EngineVariates direct{engine};
  EXPECT_EQ(draw_mix(stream.reader(), 4, 200), draw_mix(direct, 4, 200));
  EXPECT_TRUE(stream.reader().engine() == engine);
}

PrognoserConfig config_with(int particles, double ess_fraction) {
  PrognoserConfig cfg;
  cfg.with_threshold(24.0);
  cfg.filter.particle_count = particles;
  cfg.filter.ess_resample_fraction = ess_fraction;
  return cfg;
}

struct Case {
  std::string name;
  PrognoserConfig config;
  std::vector<FeatureSample> history;
};

std::vector<Case> cases() {
  const test::TrueCurve curve;
  std::vector<FeatureSample> with_bad = test::make_series(curve, 3, 0.3, 180.0);
  with_bad.insert(with_bad.begin() + 40, FeatureSample{std::numeric_limits<double>::quiet_NaN(), 1.0});
  with_bad.insert(with_bad.begin() + 70, FeatureSample{with_bad[60].flight_hours, 7.0});  // time went back
  with_bad.insert(with_bad.begin() + 90, FeatureSample{with_bad[89].flight_hours, 7.0});  // repeated time
  PrognoserConfig log_scale = config_with(500, 0.5);
  log_scale.scale = FeatureScale::kLog;
  log_scale.window_size = 50;
  return {
      {"default, 200 samples", config_with(500, 0.5), test::make_series(curve, 1, 0.3, 149.5)},
      {"log scale, 50-point window", log_scale, test::make_series(curve, 2, 0.3, 149.5)},
      {"odd batch (333 particles), resampling every step", config_with(333, 1.0),
       test::make_series(curve, 4, 0.3, 200.0)},
      {"7 particles", config_with(7, 0.5), test::make_series(curve, 5, 0.3, 100.0)},
      {"bad samples in the history", config_with(500, 0.5), with_bad},
      {"fewer samples than the filter's start", config_with(500, 0.5), test::make_series(curve, 6, 0.3, 15.0)},
      {"empty", config_with(500, 0.5), {}},
      {"1000 samples", config_with(500, 0.5), test::make_series(curve, 7, 0.3, 749.5)},
  };
}

TEST(PrognoserTwoThreads, InitializeIsTheSerialPassBitForBit) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    Prognoser serial(c.config);
    const HistoryResult hs = serial.initialize(c.history, 1);
    const std::string expected = serial.serialize();
    const RulEstimate rs = serial.predict();
    for (int run = 0; run < 5; ++run) {  // the threads interleave differently from run to run
      Prognoser parallel(c.config);
      parallel.observe(1.0, 2.0);  // discarded by initialize, as in the serial pass
      const HistoryResult hp = parallel.initialize(c.history, 2);
      EXPECT_EQ(hp.accepted, hs.accepted);
      EXPECT_EQ(hp.rejected, hs.rejected);
      ASSERT_EQ(parallel.serialize(), expected) << "run " << run;
      const RulEstimate rp = parallel.predict();
      EXPECT_EQ(rp.rul_p05_h, rs.rul_p05_h);
      EXPECT_EQ(rp.rul_p50_h, rs.rul_p50_h);
      EXPECT_EQ(rp.rul_p95_h, rs.rul_p95_h);
      // And the samples after: the engine carried on is the serial one.
      Prognoser a = serial;
      for (std::size_t k = 0; k < 5; ++k) {
        const double t = 1000.0 + static_cast<double>(k);
        EXPECT_EQ(a.observe(t, 10.0).feature_estimate, parallel.observe(t, 10.0).feature_estimate);
      }
      EXPECT_EQ(a.serialize(), parallel.serialize());
    }
  }
}

TEST(PrognoserTwoThreads, TwoCallersAtOnceBothGetTheSerialResult) {
  // One caller gets the process's helper thread, the other runs its pass alone: both exact.
  const std::vector<Case> all = cases();
  const Case& c = all[0];
  Prognoser serial(c.config);
  serial.initialize(c.history, 1);
  const std::string expected = serial.serialize();
  std::atomic<int> mismatches{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 3; ++t) {
    callers.emplace_back([&] {
      for (int run = 0; run < 4; ++run) {
        Prognoser p(c.config);
        p.initialize(c.history, 2);
        if (p.serialize() != expected) ++mismatches;
      }
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace phm::prognostics
