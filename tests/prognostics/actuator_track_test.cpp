// ActuatorTrack: the join of the feature series and the anomaly statuses that phm-prognostics runs per
// actuator. The output sequence must depend on the two series only, never on how their samples
// interleave on the bus, and must survive serialize()/deserialize() at any point.
#include "phm/prognostics/actuator_track.hpp"
#include "prognoser_v1.hpp"
#include "synthetic_series.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <random>
#include <string>
#include <vector>

namespace phm::prognostics {
namespace {

// history 0: the streaming mode (the default); 150: the history mode.
TrackConfig config(std::size_t history = 150, unsigned threads = 1) {
  TrackConfig c;
  c.prognoser.with_threshold(24.0);
  c.history_size = history;
  c.history_threads = threads;
  return c;
}
constexpr std::size_t kModes[] = {0, 150};

struct Event {
  bool feature = true;  // else an anomaly status
  std::uint64_t test_id = 0;
  double flight_hours = 0.0;
  double value = 0.0;
  bool detected = false;
};

constexpr std::uint64_t kDetection = 400;

// Features 1..n of the Eq. 24 reference curve; the anomaly service's status per test, detection
// latched from kDetection on.
std::vector<Event> features(std::size_t n) {
  const auto s = test::make_series(test::TrueCurve{}, 5, 0.2, 0.75 * static_cast<double>(n - 1));
  std::vector<Event> out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    out.push_back(Event{true, i + 1, s[i].flight_hours, s[i].feature, false});
  }
  return out;
}
std::vector<Event> statuses(std::size_t n) {
  std::vector<Event> out;
  for (std::uint64_t k = 1; k <= n; ++k) out.push_back(Event{false, k, 0.0, 0.0, k >= kDetection});
  return out;
}

// Merges the two streams, each kept in order, with a seeded random interleaving; `lag` delays the
// statuses by that many features (the anomaly service running behind).
std::vector<Event> interleave(std::uint64_t seed, std::size_t lag, std::size_t n) {
  const auto f = features(n);
  const auto a = statuses(n);
  std::mt19937_64 rng(seed);
  std::vector<Event> out;
  std::size_t i = 0, j = 0;
  while (i < f.size() || j < a.size()) {
    const bool status_allowed = j < a.size() && (j + lag < i || i == f.size());
    const bool take_feature = i < f.size() && (!status_allowed || rng() % 2 == 0);
    if (take_feature) {
      out.push_back(f[i++]);
    } else if (j < a.size()) {
      out.push_back(a[j++]);
    }
  }
  return out;
}

using Published = std::vector<std::pair<std::uint64_t, std::string>>;

std::string key(const TrackOutput& o) {
  const RulEstimate& e = o.estimate;
  return nlohmann::json{o.flight_hours, e.valid, e.rul_p05_h, e.rul_p50_h, e.rul_p95_h, e.a, e.b, e.c, e.d, e.origin_h}
      .dump();
}

// Runs the events; restart_every > 0 serializes and restores the track every that many events.
Published run(const std::vector<Event>& events, std::size_t restart_every = 0, std::size_t history = 150,
              unsigned threads = 1) {
  ActuatorTrack t(config(history, threads));
  Published out;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Event& e = events[k];
    const TrackResult r = e.feature ? t.on_feature(e.test_id, e.flight_hours, e.value)
                                    : t.on_anomaly(e.test_id, e.detected);
    EXPECT_EQ(r.reject, TrackReject::kNone) << "event " << k;
    EXPECT_EQ(r.forced_releases, 0u);
    for (const TrackOutput& o : r.outputs) out.emplace_back(o.test_id, key(o));
    if (restart_every > 0 && k % restart_every == restart_every - 1) {
      const std::string saved = t.serialize();
      auto restored = ActuatorTrack::deserialize(config(history, threads), saved);
      EXPECT_TRUE(restored.has_value()) << restored.error;
      if (!restored) return out;
      EXPECT_EQ(restored->serialize(), saved);
      t = std::move(*restored);
    }
  }
  return out;
}

constexpr std::size_t kN = 560;

TEST(ActuatorTrack, StartsAtTheDetectionAndPublishesAfterEveryLaterFeature) {
  for (std::size_t history : kModes) {
    SCOPED_TRACE(testing::Message() << "history_size " << history);
    const Published p = run(interleave(1, 0, kN), 0, history);
    ASSERT_EQ(p.size(), kN - kDetection + 1);
    for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p[i].first, kDetection + i);
  }
}

TEST(ActuatorTrack, OutputDoesNotDependOnHowTheStreamsInterleave) {
  for (std::size_t history : kModes) {
    SCOPED_TRACE(testing::Message() << "history_size " << history);
    const Published reference = run(interleave(1, 0, kN), 0, history);
    // The anomaly service 0, 3 or 120 features behind, random interleavings; 120 behind with
    // history_size 150 pushed the oldest features out of the old node's history before the detection
    // arrived (the bug this class fixes).
    for (std::size_t lag : {0u, 3u, 120u}) {
      for (std::uint64_t seed : {2u, 3u}) {
        SCOPED_TRACE(testing::Message() << "lag " << lag << " seed " << seed);
        EXPECT_EQ(run(interleave(seed, lag, kN), 0, history), reference);
      }
    }
    // Every status first (the features delayed instead).
    std::vector<Event> statuses_first = statuses(kN);
    for (const Event& e : features(kN)) statuses_first.push_back(e);
    EXPECT_EQ(run(statuses_first, 0, history), reference);
  }
}

TEST(ActuatorTrack, RestartAtAnyPointContinuesTheSameSequence) {
  for (std::size_t history : kModes) {
    const auto events = interleave(4, 7, kN);
    const Published reference = run(events, 0, history);
    for (std::size_t every : {1u, 37u, 250u}) {
      SCOPED_TRACE(testing::Message() << "history_size " << history << ", restart every " << every << " events");
      EXPECT_EQ(run(events, every, history), reference);
    }
  }
}

// What each mode feeds the prognoser: the streaming mode every feature from the first, the history
// mode the last history_size features up to the detection. Each equals a Prognoser fed just that.
TEST(ActuatorTrack, EachModeEqualsAPrognoserFedItsFeatures) {
  const auto f = features(kN);
  for (std::size_t history : kModes) {
    SCOPED_TRACE(testing::Message() << "history_size " << history);
    Prognoser p(config(history).prognoser);
    const std::size_t first = history == 0 ? 0 : kDetection - history;  // index of the first feature fed
    Published expected;
    for (std::size_t i = first; i < f.size(); ++i) {
      ASSERT_TRUE(p.observe(f[i].flight_hours, f[i].value).accepted);
      if (f[i].test_id >= kDetection)
        expected.emplace_back(f[i].test_id, key(TrackOutput{f[i].test_id, f[i].flight_hours, p.predict()}));
    }
    EXPECT_EQ(run(interleave(5, 2, kN), 0, history), expected);
  }
  // The two modes differ (what the prognoser saw before the detection differs).
  EXPECT_NE(run(interleave(5, 2, kN), 0, 0), run(interleave(5, 2, kN), 0, 150));
}

// history_threads 2 (the service's default): the start's pass over the history on two threads publishes
// exactly what one thread does, restarts included (both read the start's variates the tracks made;
// EachModeEqualsAPrognoserFedItsFeatures holds them to a Prognoser fed by observe()).
TEST(ActuatorTrack, AStartOnTwoThreadsPublishesWhatOneThreadDoes) {
  for (const std::size_t restart_every : {std::size_t{0}, std::size_t{97}}) {
    SCOPED_TRACE(testing::Message() << "restart every " << restart_every << " events");
    const Published one = run(interleave(5, 2, kN), restart_every, 150, 1);
    ASSERT_FALSE(one.empty());
    EXPECT_EQ(run(interleave(5, 2, kN), restart_every, 150, 2), one);
  }
}

TEST(ActuatorTrack, AStreamingTrackCostsOnePredictionAtTheStart) {
  ActuatorTrack t(config(0));
  for (const Event& e : features(kDetection)) {
    t.on_feature(e.test_id, e.flight_hours, e.value);
    t.on_anomaly(e.test_id, false);
  }
  ASSERT_TRUE(t.prognoser().has_value());  // before the detection: observed already
  EXPECT_FALSE(t.started());
  EXPECT_EQ(t.prognoser()->accepted_count(), kDetection);
  const std::string before = t.prognoser()->serialize();
  const TrackResult r = t.on_anomaly(kDetection, true);  // the detection's feature was processed
  EXPECT_TRUE(r.started);
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].test_id, kDetection);
  EXPECT_EQ(t.prognoser()->serialize(), before);  // no filter cycle at the start
}

// A history-mode track written before its start and read with history_size 0 streams from then on,
// its prognoser fed the history it had (what its start would have done with it).
TEST(ActuatorTrack, AHistoryTrackReadInStreamingModeObservesItsHistory) {
  const auto f = features(kN);
  ActuatorTrack old(config(150));
  const std::size_t cut = 300;  // events before the restart: features and statuses 1..cut
  for (std::size_t i = 0; i < cut; ++i) {
    old.on_feature(f[i].test_id, f[i].flight_hours, f[i].value);
    old.on_anomaly(f[i].test_id, false);
  }
  auto t = ActuatorTrack::deserialize(config(0), old.serialize());
  ASSERT_TRUE(t.has_value()) << t.error;
  EXPECT_TRUE(t->streaming());
  Prognoser p(config(0).prognoser);
  for (std::size_t i = cut - 150; i < cut; ++i) p.observe(f[i].flight_hours, f[i].value);
  ASSERT_TRUE(t->prognoser().has_value());
  EXPECT_EQ(t->prognoser()->serialize(), p.serialize());
  // It stays a streaming track across a restart, whatever the configuration then.
  auto again = ActuatorTrack::deserialize(config(150), t->serialize());
  ASSERT_TRUE(again.has_value()) << again.error;
  EXPECT_TRUE(again->streaming());
}

TEST(ActuatorTrack, AFeatureTheAnomalyServiceRejectedIsReleasedByTheNextStatus) {
  ActuatorTrack t(config(0));
  EXPECT_TRUE(t.on_feature(1, 0.0, 5.0).outputs.empty());
  EXPECT_TRUE(t.on_feature(2, 0.75, 5.0).outputs.empty());
  EXPECT_EQ(t.waiting(), 2u);
  t.on_anomaly(2, false);  // no status for test 1
  EXPECT_EQ(t.waiting(), 0u);
}

TEST(ActuatorTrack, RejectsBadSamplesWithoutChangingTheState) {
  for (std::size_t history : kModes) {
    SCOPED_TRACE(testing::Message() << "history_size " << history);
    ActuatorTrack t(config(history));
    t.on_feature(5, 3.0, 5.0);
    const std::string before = t.serialize();
    EXPECT_EQ(t.on_feature(6, 3.5, std::nan("")).reject, TrackReject::kNonFiniteFeature);
    EXPECT_EQ(t.on_feature(6, -1.0, 5.0).reject, TrackReject::kBadFlightHours);
    EXPECT_EQ(t.on_feature(6, std::numeric_limits<double>::infinity(), 5.0).reject, TrackReject::kBadFlightHours);
    EXPECT_EQ(t.on_feature(5, 3.5, 5.0).reject, TrackReject::kOutOfOrderTestId);
    EXPECT_EQ(t.on_feature(4, 3.5, 5.0).reject, TrackReject::kOutOfOrderTestId);
    EXPECT_EQ(t.on_feature(6, 2.9, 5.0).reject, TrackReject::kTimeWentBackwards);
    EXPECT_EQ(t.serialize(), before);
    // Equal flight hours are a second measurement at the same time (§5.1: post-flight check of one
    // mission and pre-flight check of the next), not an error.
    EXPECT_EQ(t.on_feature(6, 3.0, 5.1).reject, TrackReject::kNone);
  }
}

TEST(ActuatorTrack, ALongSilenceOfTheAnomalyServiceReleasesTheOldestFeatures) {
  TrackConfig c = config();
  c.max_waiting = 10;
  ActuatorTrack t(c);
  std::size_t forced = 0;
  for (std::uint64_t k = 1; k <= 25; ++k) forced += t.on_feature(k, 0.75 * static_cast<double>(k), 5.0).forced_releases;
  EXPECT_EQ(forced, 15u);
  EXPECT_EQ(t.waiting(), 10u);
}

TEST(ActuatorTrack, ReadsTheStateOfTheServiceBeforeThisClass) {
  // The node's former format: history [t "%a", y "%a", test id], no prognoser yet.
  const std::string legacy = R"({"history":[["0x0p+0","0x1.4p+2",1],["0x1.8p-1","0x1.4p+2",2]],)"
                             R"("detected_at_test":0,"pending_detection":null,"last_test_id":2,"prognoser":null})";
  auto t = ActuatorTrack::deserialize(config(), legacy);
  ASSERT_TRUE(t.has_value()) << t.error;
  EXPECT_EQ(t->last_test_id(), 2u);
  EXPECT_EQ(t->on_feature(2, 1.5, 5.0).reject, TrackReject::kOutOfOrderTestId);
  EXPECT_EQ(t->on_feature(3, 0.5, 5.0).reject, TrackReject::kTimeWentBackwards);  // last at 0.75 h
  // Read with history_size 0, the same state streams from then on: its history fed to a prognoser.
  auto streaming = ActuatorTrack::deserialize(config(0), legacy);
  ASSERT_TRUE(streaming.has_value()) << streaming.error;
  EXPECT_TRUE(streaming->streaming());
  ASSERT_TRUE(streaming->prognoser().has_value());
  EXPECT_EQ(streaming->prognoser()->accepted_count(), 2u);
  EXPECT_FALSE(ActuatorTrack::deserialize(config(), "{").has_value());
  EXPECT_FALSE(ActuatorTrack::deserialize(config(), R"({"format":"other","prognoser":null,"detected_at_test":0})"));
}

TEST(ActuatorTrack, ReadsFormatOne) {
  // Format /1 (no modes; the prognoser, once started, as the text of its own JSON): a history track.
  ActuatorTrack t(config(150));
  const auto f = features(kN);
  const auto a = statuses(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    t.on_feature(f[i].test_id, f[i].flight_hours, f[i].value);
    t.on_anomaly(a[i].test_id, a[i].detected);
  }
  ASSERT_TRUE(t.started());
  nlohmann::json j = nlohmann::json::parse(t.serialize());
  j["format"] = ActuatorTrack::kFormatV1;
  j.erase("streaming");
  j.erase("started");
  // The Prognoser of then: format /1, arrays of hex-float strings, embedded as a text.
  j["prognoser"] = test::as_prognoser_format_v1(j["prognoser"]).dump();
  auto v1 = ActuatorTrack::deserialize(config(150), j.dump());
  ASSERT_TRUE(v1.has_value()) << v1.error;
  EXPECT_EQ(v1->serialize(), t.serialize());
  // Inconsistent modes are refused.
  j = nlohmann::json::parse(t.serialize());
  j["started"] = false;
  EXPECT_FALSE(ActuatorTrack::deserialize(config(150), j.dump()).has_value());
  j["streaming"] = true;
  j["history"] = nlohmann::json::array({{1, "0x0p+0", "0x1p+0"}});
  EXPECT_FALSE(ActuatorTrack::deserialize(config(0), j.dump()).has_value());
}

}  // namespace
}  // namespace phm::prognostics
