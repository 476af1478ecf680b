// Prognoser::initialize with two threads against the serial pass, bit for bit (prognoser_history.cpp),
// and VariateStream against the engine it stands for (variate_stream.hpp).
#include "phm/prognostics/prognoser.hpp"
#include "phm/prognostics/random.hpp"

#include "history_helper.hpp"  // services/prognostics/core/src (internal)
#include "synthetic_series.hpp"
#include "variate_stream.hpp"  // services/prognostics/core/src (internal)

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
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

// draw_mix from a stream's reader, with a thread producing chunks for it when `helper`; `after` is the
// reader's engine once done. The stream is closed on return.
std::vector<double> draw_from_stream(detail::VariateStream& stream, bool helper, std::uint64_t mix_seed, int draws,
                                     std::mt19937_64& after) {
  std::thread producer;
  if (helper) {
    producer = std::thread([&stream] {
      while (stream.wait_until_behind()) stream.produce_if_behind();
    });
  }
  std::vector<double> got = draw_mix(stream.reader(), mix_seed, draws);
  after = stream.reader().engine();
  stream.close();
  if (producer.joinable()) producer.join();
  return got;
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
      std::mt19937_64 after;
      const std::vector<double> got = draw_from_stream(stream, helper, seed + 7, 400, after);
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

TEST(VariateStream, NormalsAreNormalBatchsBitForBit) {
  // Every batch size to 1000, each after a different number of uniforms (so from a different word of a
  // chunk, across chunk ends), against NormalBatch drawing from the engine itself: Eigen's packet path for
  // the batch's whole packets and its scalar path for the rest (variate_stream.hpp).
  std::mt19937_64 engine(11);
  EngineVariates direct{engine};
  detail::VariateStream stream(std::mt19937_64(11), 3);
  detail::VariateReader& reader = stream.reader();
  NormalBatch batch(1000);
  std::vector<double> got(1000);
  std::size_t compared = 0;
  for (std::size_t n = 1; n <= 1000; ++n) {
    for (std::size_t k = 0; k < (n * 131) % 17; ++k) ASSERT_EQ(reader.uniform01(), direct.uniform01());
    Eigen::ArrayXd want(static_cast<Eigen::Index>(n));
    batch.fill_from(direct, want);
    reader.normals(got.data(), n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(got[i], want(static_cast<Eigen::Index>(i))) << n << " " << i;
    compared += n;
  }
  EXPECT_EQ(compared, 500500U);
  EXPECT_TRUE(reader.engine() == engine);
}

TEST(VariateStream, ReadsATableThenProducesFromItsEnd) {
  // A table of three chunks, read through and past its end, by a reader alone and with a helper; the same
  // stream reset without it and with another engine's table (ignored) reads the engine too.
  const auto table = std::make_shared<const detail::VariateTable>(std::mt19937_64(21), 3);
  const auto other = std::make_shared<const detail::VariateTable>(std::mt19937_64(22), 2);
  std::mt19937_64 engine(21);
  EngineVariates direct{engine};
  const std::vector<double> expected = draw_mix(direct, 9, 600);
  for (const bool helper : {false, true}) {
    SCOPED_TRACE(helper ? "with a producing helper" : "reader alone");
    detail::VariateStream stream(4);
    for (const auto& t : {table, other, std::shared_ptr<const detail::VariateTable>{}, table}) {
      stream.reset(std::mt19937_64(21), t);
      std::mt19937_64 after;
      const std::vector<double> got = draw_from_stream(stream, helper, 9, 600, after);
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << "draw " << i;
      EXPECT_TRUE(after == engine);
    }
  }
  // The draws went past the table (about 1600 words per chunk of polar points).
  EXPECT_GT(expected.size(), 3U * detail::VariateChunk::kWords);
}

// The serial pass, by definition: reset() and observe() of every sample (initialize(history, 1) reads the
// table instead when there is one).
Prognoser serial_pass(const PrognoserConfig& config, const std::vector<FeatureSample>& history, HistoryResult& r) {
  Prognoser p(config);
  r = HistoryResult{};
  for (const FeatureSample& s : history) ++(p.observe(s.flight_hours, s.feature).accepted ? r.accepted : r.rejected);
  return p;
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
      // Few particles (odd, the fewest validate() accepts is 10): a variate chunk spans many filter cycles.
      {"11 particles", config_with(11, 0.5), test::make_series(curve, 5, 0.3, 100.0)},
      {"bad samples in the history", config_with(500, 0.5), with_bad},
      {"fewer samples than the filter's start", config_with(500, 0.5), test::make_series(curve, 6, 0.3, 15.0)},
      {"empty", config_with(500, 0.5), {}},
      {"1000 samples", config_with(500, 0.5), test::make_series(curve, 7, 0.3, 749.5)},
  };
}

TEST(PrognoserTwoThreads, InitializeIsTheSerialPassBitForBit) {
  std::uint64_t seed = 1000;  // one per run below: the tables are per process and seed
  for (const Case& base : cases()) {
    for (const int table : {0, 1, 2}) {  // no table; one for a third of the history; one for all of it
      Case c = base;
      c.config.filter.seed = ++seed;
      SCOPED_TRACE(c.name + (table == 0 ? ", no table" : table == 1 ? ", a short table" : ", a full table"));
      // A Prognoser is only ever made from a configuration validate() accepts (its constructor asserts it).
      ASSERT_FALSE(c.config.validate().has_value()) << *c.config.validate();
      if (table == 1) Prognoser::prepare_history_start(c.config, c.history.size() / 3);
      if (table == 2) Prognoser::prepare_history_start(c.config, c.history.size());
      HistoryResult hs;
      const Prognoser serial = serial_pass(c.config, c.history, hs);
      const std::string expected = serial.serialize();
      const RulEstimate rs = serial.predict();
      for (int run = 0; run < 6; ++run) {               // the threads interleave differently from run to run
        const unsigned threads = run % 2 == 0 ? 2 : 1;  // one thread: the table's reader, when there is one
        SCOPED_TRACE(testing::Message() << threads << " thread(s)");
        Prognoser parallel(c.config);
        parallel.observe(1.0, 2.0);  // discarded by initialize, as in the serial pass
        const HistoryResult hp = parallel.initialize(c.history, threads);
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
}

// What a job throws on the helper thread does not end the process (std::terminate, as it did): failed()
// turns true for the caller to stop waiting for it, finish() hands the exception over, to be rethrown on the
// caller's thread (Prognoser::initialize does), and the helper takes the next job.
TEST(HistoryHelper, AJobThatThrowsIsHandedToTheCallerAndTheHelperGoesOn) {
  detail::HistoryHelper helper(2);
  ASSERT_TRUE(helper.try_reserve());
  EXPECT_FALSE(helper.try_reserve()) << "one job at a time";
  helper.start([](void*) { throw std::runtime_error("the model chain failed"); }, nullptr);
  const std::exception_ptr e = helper.finish();
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(helper.failed());
  try {
    std::rethrow_exception(e);
  } catch (const std::runtime_error& x) {
    EXPECT_STREQ(x.what(), "the model chain failed");
  }
  ASSERT_TRUE(helper.try_reserve());
  EXPECT_FALSE(helper.failed());
  std::atomic<int> ran{0};
  helper.start([](void* count) { ++*static_cast<std::atomic<int>*>(count); }, &ran);
  EXPECT_EQ(helper.finish(), nullptr);
  EXPECT_EQ(ran.load(), 1);
}

TEST(PrognoserTwoThreads, TwoCallersAtOnceBothGetTheSerialResult) {
  // One caller gets the process's helper thread, the others run their pass alone (one of them asking for
  // one thread): all exact, all reading the one table at once.
  const std::vector<Case> all = cases();
  Case c = all[0];
  c.config.filter.seed = 999;
  Prognoser::prepare_history_start(c.config, c.history.size());
  HistoryResult r;
  const std::string expected = serial_pass(c.config, c.history, r).serialize();
  std::atomic<int> mismatches{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 3; ++t) {
    callers.emplace_back([&, t] {
      for (int run = 0; run < 4; ++run) {
        Prognoser p(c.config);
        p.initialize(c.history, t == 2 ? 1 : 2);
        if (p.serialize() != expected) ++mismatches;
      }
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace phm::prognostics
