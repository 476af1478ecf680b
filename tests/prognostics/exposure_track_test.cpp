// ActuatorTrack with the exposure model: the test commands' segments, the features and the anomaly
// statuses joined per actuator. The output must depend on the three series only, not on how they
// interleave, survive a restart at any point, and count a command that never comes or comes late.
#include "phm/prognostics/actuator_track.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace phm::prognostics {
namespace {

constexpr std::uint64_t kTests = 260, kDetection = 150;

ExposureConfig exposure_config() {
  ExposureConfig e;
  e.future_paths = 16;
  e.future_missions = 128;
  return e;
}

TrackConfig config(std::size_t history = 100, std::size_t max_waiting = 1024) {
  static const auto future = std::make_shared<const FutureExposure>(exposure_config());
  TrackConfig c;
  c.prognoser.scale = FeatureScale::kLog;  // no health map: the feature is W_f itself
  c.prognoser.with_threshold(0.6);
  c.prognoser.filter.particle_count = 200;
  c.history_size = history;
  c.max_waiting = max_waiting;
  c.model = ModelKind::kExposure;
  c.exposure = exposure_config();
  c.future = future;
  return c;
}

enum class Kind { kCommand, kFeature, kStatus };
struct Event {
  Kind kind;
  std::uint64_t test_id;
  double flight_hours = 0.0;
  double value = 0.0;
  bool detected = false;
  std::vector<plant::ReportedSegment> segments;
};

// One check per mission: test k follows mission k − 1 (test 1 before any flight). W_f grows on the
// line ln W_f = ln 0.003 + 0.03·E of the flown exposure, with 10 % multiplicative noise.
struct Series {
  std::vector<Event> commands, features, statuses;
};
Series series() {
  Series s;
  const ExposureConfig e = exposure_config();
  sequencer::MissionPlanner planner(9, e.climate);
  plant::ExposureClock clock;
  clock.winding_temp_c = e.initial_winding_temp_c;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<plant::ReportedSegment> flown;
  for (std::uint64_t k = 1; k <= kTests; ++k) {
    clock.apply_missions(e.params, e.law, flown);
    s.commands.push_back(Event{Kind::kCommand, k, clock.operated_h, 0.0, false, flown});
    s.features.push_back(Event{
        Kind::kFeature, k, clock.operated_h, std::exp(std::log(0.003) + 0.03 * clock.exposure_h + g(rng)), false, {}});
    s.statuses.push_back(Event{Kind::kStatus, k, 0.0, 0.0, k >= kDetection, {}});
    flown.clear();
    for (const sequencer::Segment& seg : planner.next().flight)
      flown.push_back({seg.duration_h, seg.ambient_start_c, seg.ambient_end_c, seg.load_fraction, seg.mission});
  }
  return s;
}

// The three streams merged, each in order; `feature_lead` lets a feature overtake up to that many
// commands (the command delayed on the bus or replayed after the feature).
std::vector<Event> interleave(std::uint64_t seed, std::size_t feature_lead) {
  const Series s = series();
  std::mt19937_64 rng(seed);
  std::vector<Event> out;
  std::size_t c = 0, f = 0, a = 0;
  while (c < s.commands.size() || f < s.features.size() || a < s.statuses.size()) {
    const bool can_c = c < s.commands.size();
    const bool can_f = f < s.features.size() && f < c + feature_lead;  // lead 0: after its command
    const bool can_a = a < s.statuses.size() && a < f;
    const unsigned pick = static_cast<unsigned>(rng() % 3);
    // The drawn stream if it can go, else the first that can: the fallbacks repeat the drawn branches.
    // NOLINTBEGIN(bugprone-branch-clone)
    if (pick == 0 && can_c)
      out.push_back(s.commands[c++]);
    else if (pick == 1 && can_f)
      out.push_back(s.features[f++]);
    else if (pick == 2 && can_a)
      out.push_back(s.statuses[a++]);
    else if (can_c)
      out.push_back(s.commands[c++]);
    else if (f < s.features.size())
      out.push_back(s.features[f++]);
    else
      out.push_back(s.statuses[a++]);
    // NOLINTEND(bugprone-branch-clone)
  }
  return out;
}

struct RunResult {
  std::vector<std::pair<std::uint64_t, std::string>> published;
  std::size_t missing = 0, late = 0, forced = 0;
};

std::string key(const TrackOutput& o) {
  const RulEstimate& e = o.estimate;
  return nlohmann::json{o.flight_hours, e.valid, e.rul_p05_h, e.rul_p50_h, e.rul_p95_h, e.exposure_h}.dump();
}

RunResult run(const std::vector<Event>& events, std::size_t restart_every = 0, std::size_t history = 100,
              std::size_t max_waiting = 1024) {
  const TrackConfig cfg = config(history, max_waiting);
  ActuatorTrack t(cfg);
  RunResult out;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Event& e = events[k];
    const TrackResult r = e.kind == Kind::kCommand   ? t.on_test_command(e.test_id, e.segments)
                          : e.kind == Kind::kFeature ? t.on_feature(e.test_id, e.flight_hours, e.value)
                                                     : t.on_anomaly(e.test_id, e.detected);
    EXPECT_EQ(r.reject, TrackReject::kNone) << "event " << k << ": " << r.detail;
    out.missing += r.missing_commands;
    out.late += r.late_commands;
    out.forced += r.forced_releases;
    for (const TrackOutput& o : r.outputs) out.published.emplace_back(o.test_id, key(o));
    if (restart_every > 0 && k % restart_every == restart_every - 1) {
      const std::string saved = t.serialize();
      auto restored = ActuatorTrack::deserialize(cfg, saved);
      EXPECT_TRUE(restored.has_value()) << restored.error;
      if (!restored) return out;
      EXPECT_EQ(restored->serialize(), saved);
      t = std::move(*restored);
    }
  }
  return out;
}

// Commands first, then each test's feature, then its status: the order of the bus.
std::vector<Event> in_order() {
  const Series s = series();
  std::vector<Event> out;
  for (std::size_t k = 0; k < s.commands.size(); ++k) {
    out.push_back(s.commands[k]);
    out.push_back(s.features[k]);
    out.push_back(s.statuses[k]);
  }
  return out;
}

TEST(ExposureTrack, StartsAtTheDetectionAndPublishesInExposure) {
  for (std::size_t history : {std::size_t{0}, std::size_t{100}}) {
    SCOPED_TRACE(testing::Message() << "history_size " << history);
    const RunResult r = run(in_order(), 0, history);
    ASSERT_EQ(r.published.size(), kTests - kDetection + 1);
    for (std::size_t i = 0; i < r.published.size(); ++i) EXPECT_EQ(r.published[i].first, kDetection + i);
    EXPECT_EQ(r.missing, 0u);
    EXPECT_EQ(r.late, 0u);
    // The exposure of the last estimate is the clock's after the last command.
    const nlohmann::json last = nlohmann::json::parse(r.published.back().second);
    EXPECT_GT(last[5].get<double>(), 0.0);
  }
}

TEST(ExposureTrack, OutputDoesNotDependOnHowTheStreamsInterleave) {
  const RunResult reference = run(in_order());
  ASSERT_FALSE(reference.published.empty());
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (std::size_t lead : {std::size_t{0}, std::size_t{5}, std::size_t{40}}) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << " feature lead " << lead);
      const RunResult r = run(interleave(seed, lead));
      EXPECT_EQ(r.published, reference.published);
      EXPECT_EQ(r.missing, 0u);
    }
  }
}

TEST(ExposureTrack, RestartAtAnyPointContinuesTheSameSequence) {
  const std::vector<Event> events = interleave(7, 5);
  const RunResult reference = run(events);
  for (std::size_t every : {std::size_t{1}, std::size_t{41}, std::size_t{300}}) {
    SCOPED_TRACE(testing::Message() << "restart every " << every);
    EXPECT_EQ(run(events, every).published, reference.published);
  }
}

TEST(ExposureTrack, AMissingCommandIsCountedAndALateOneToo) {
  const std::vector<Event> events = in_order();
  // The command of test 60 is lost: the next one's missions do not follow the last applied, and the
  // gap is counted; every estimate is still published.
  std::vector<Event> lost;
  for (const Event& e : events)
    if (!(e.kind == Kind::kCommand && e.test_id == 60)) lost.push_back(e);
  const RunResult r = run(lost, 0, 100, 8);
  EXPECT_EQ(r.missing, 1u);
  EXPECT_EQ(r.late, 0u);
  EXPECT_EQ(r.published.size(), kTests - kDetection + 1);
  // Every command from 60 on held back until after feature 80: features wait for them until max_waiting
  // (8) are waiting, then go on with the exposure known then (counted missing); the held commands then
  // come late (counted), and their missions are applied. (A command older than the newest one seen is a
  // duplicate, as the replay after a restart delivers: ignored, its missions counted missing if never
  // applied, as above.)
  std::vector<Event> held, later;
  bool released = false;
  for (const Event& e : events) {
    if (!released && e.kind == Kind::kCommand && e.test_id >= 60) {
      later.push_back(e);
      continue;
    }
    held.push_back(e);
    if (e.kind == Kind::kFeature && e.test_id == 80) {
      held.insert(held.end(), later.begin(), later.end());
      released = true;
    }
  }
  const RunResult l = run(held, 0, 100, 8);
  EXPECT_GE(l.missing, 1u);
  EXPECT_GE(l.late, 1u);
  EXPECT_EQ(l.published.size(), kTests - kDetection + 1);
}

TEST(ExposureTrack, ADeserializedTrackOfTheOtherModelIsRefused) {
  ActuatorTrack t(config());
  for (const Event& e : in_order()) {
    if (e.test_id > 40) break;
    if (e.kind == Kind::kCommand) t.on_test_command(e.test_id, e.segments);
    if (e.kind == Kind::kFeature) t.on_feature(e.test_id, e.flight_hours, e.value);
  }
  TrackConfig paper = config();
  paper.model = ModelKind::kPaper;
  const auto as_paper = ActuatorTrack::deserialize(paper, t.serialize());
  EXPECT_FALSE(as_paper);
  EXPECT_FALSE(as_paper.error.empty());
}

}  // namespace
}  // namespace phm::prognostics
