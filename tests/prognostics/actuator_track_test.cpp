// ActuatorTrack: the join of the feature series and the anomaly statuses that phm-prognostics runs per
// actuator. The output sequence must depend on the two series only, never on how their samples
// interleave on the bus, and must survive serialize()/deserialize() at any point.
#include "phm/prognostics/actuator_track.hpp"
#include "synthetic_series.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <random>
#include <string>
#include <vector>

namespace phm::prognostics {
namespace {

TrackConfig config() {
  TrackConfig c;
  c.prognoser.with_threshold(24.0);
  c.history_size = 150;
  return c;
}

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
  return nlohmann::json{o.flight_hours, e.valid, e.rul_p05_h, e.rul_p50_h, e.rul_p95_h, e.a, e.b, e.c, e.d, e.origin_h}.dump();
}

// Runs the events; restart_every > 0 serializes and restores the track every that many events.
Published run(const std::vector<Event>& events, std::size_t restart_every = 0) {
  ActuatorTrack t(config());
  Published out;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Event& e = events[k];
    const TrackResult r = e.feature ? t.on_feature(e.test_id, e.flight_hours, e.value) : t.on_anomaly(e.test_id, e.detected);
    EXPECT_EQ(r.reject, TrackReject::kNone) << "event " << k;
    EXPECT_EQ(r.forced_releases, 0u);
    for (const TrackOutput& o : r.outputs) out.emplace_back(o.test_id, key(o));
    if (restart_every > 0 && k % restart_every == restart_every - 1) {
      std::string error;
      const std::string saved = t.serialize();
      auto restored = ActuatorTrack::deserialize(config(), saved, &error);
      EXPECT_TRUE(restored.has_value()) << error;
      if (!restored) return out;
      EXPECT_EQ(restored->serialize(), saved);
      t = std::move(*restored);
    }
  }
  return out;
}

constexpr std::size_t kN = 560;

TEST(ActuatorTrack, StartsAtTheDetectionAndPublishesAfterEveryLaterFeature) {
  const Published p = run(interleave(1, 0, kN));
  ASSERT_EQ(p.size(), kN - kDetection + 1);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p[i].first, kDetection + i);
}

TEST(ActuatorTrack, OutputDoesNotDependOnHowTheStreamsInterleave) {
  const Published reference = run(interleave(1, 0, kN));
  // The anomaly service 0, 3 or 120 features behind, random interleavings; 120 behind with
  // history_size 150 pushed the oldest features out of the old node's history before the detection
  // arrived (the bug this class fixes).
  for (std::size_t lag : {0u, 3u, 120u}) {
    for (std::uint64_t seed : {2u, 3u}) {
      SCOPED_TRACE(testing::Message() << "lag " << lag << " seed " << seed);
      EXPECT_EQ(run(interleave(seed, lag, kN)), reference);
    }
  }
  // Every status first (the features delayed instead).
  std::vector<Event> statuses_first = statuses(kN);
  for (const Event& e : features(kN)) statuses_first.push_back(e);
  EXPECT_EQ(run(statuses_first), reference);
}

TEST(ActuatorTrack, RestartAtAnyPointContinuesTheSameSequence) {
  const auto events = interleave(4, 7, kN);
  const Published reference = run(events);
  for (std::size_t every : {1u, 37u, 250u}) {
    SCOPED_TRACE(testing::Message() << "restart every " << every << " events");
    EXPECT_EQ(run(events, every), reference);
  }
}

TEST(ActuatorTrack, AFeatureTheAnomalyServiceRejectedIsReleasedByTheNextStatus) {
  ActuatorTrack t(config());
  EXPECT_TRUE(t.on_feature(1, 0.0, 5.0).outputs.empty());
  EXPECT_TRUE(t.on_feature(2, 0.75, 5.0).outputs.empty());
  EXPECT_EQ(t.waiting(), 2u);
  t.on_anomaly(2, false);  // no status for test 1
  EXPECT_EQ(t.waiting(), 0u);
}

TEST(ActuatorTrack, RejectsBadSamplesWithoutChangingTheState) {
  ActuatorTrack t(config());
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
  std::string error;
  auto t = ActuatorTrack::deserialize(config(), legacy, &error);
  ASSERT_TRUE(t.has_value()) << error;
  EXPECT_EQ(t->last_test_id(), 2u);
  EXPECT_EQ(t->on_feature(2, 1.5, 5.0).reject, TrackReject::kOutOfOrderTestId);
  EXPECT_EQ(t->on_feature(3, 0.5, 5.0).reject, TrackReject::kTimeWentBackwards);  // last at 0.75 h
  EXPECT_FALSE(ActuatorTrack::deserialize(config(), "{", &error).has_value());
  EXPECT_FALSE(ActuatorTrack::deserialize(config(), R"({"format":"other","prognoser":null,"detected_at_test":0})", &error));
}

}  // namespace
}  // namespace phm::prognostics
