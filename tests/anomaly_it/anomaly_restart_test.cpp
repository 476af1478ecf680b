// anomaly_restart_test.cpp: phm-anomaly with --state-dir, fed a seeded feature series (a step change
// of f1) by this test process, SIGKILLed mid-series and restarted on the same state directory, then fed
// the rest. The statuses after the restart (confidence, detected, detection flight hours) equal those of
// an undisturbed run on the same series, and features the service has already processed (transient-local
// replays of the still-running writer, and an explicit re-send with a different value) are not counted
// again. Both detectors: the particle filter's state includes its random-number generator.
// Assertions are on DDS samples only.
#include "../integration/harness.hpp"

#include "phm/common/idl_util.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <thread>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kLength = 220;     // features in the series
constexpr std::size_t kStep = 140;       // f1 steps up here (after the 100-value baseline)
constexpr std::size_t kKillAfter = 125;  // the service is killed after this many features

struct Point {
  uint64_t test_id;
  double flight_hours;
  double f1;
};

// Seeded series: healthy f1 = 6 A + N(0, 0.3 A), +1.5 A from kStep on (splitmix64 + Box-Muller, so
// the values do not depend on the standard library's distributions).
std::vector<Point> make_series(uint64_t seed) {
  uint64_t state = seed;
  auto next = [&state] {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  std::vector<Point> out;
  for (std::size_t k = 0; k < kLength; ++k) {
    const double u1 = 1.0 - next(), u2 = next();
    const double noise = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    out.push_back({10 + 2 * k, 0.75 * static_cast<double>(k), 6.0 + 0.3 * noise + (k >= kStep ? 1.5 : 0.0)});
  }
  return out;
}

phm_FeatureSample sample(const std::string& actuator, const Point& p) {
  phm_FeatureSample s{};
  idl::set_string(s.actuator_id, actuator);
  s.test_id = p.test_id;
  s.flight_hours = p.flight_hours;
  s.f1 = p.f1;
  s.f2 = s.f3 = s.fv = s.i_neg_a = s.i_pos_a = s.neg_seq_ratio = s.z_neg_ohm = idl::kNaN;
  return s;
}

// Waits for a ServiceStatus of phm-anomaly/<instance> from process `pid` in the ACTIVE state.
bool wait_active(dds::Subscription<phm_ServiceStatus>& sub, const TestBus& bus, const std::string& instance,
                 pid_t pid) {
  bool ok = false;
  collect<phm_ServiceStatus>(
      sub, 15s,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          ok = ok || (j.at("instance") == instance && j.at("pid").get<pid_t>() == pid &&
                      j.at("state") == static_cast<int>(phm_ACTIVE));
        }
        return ok;
      },
      bus.participant());
  return ok;
}

// Waits until the writer has matched one more reader than `before` (cumulative count: a reader of a
// killed process stays matched until its lease expires).
bool wait_new_match(dds::Publisher<phm_FeatureSample>& pub, uint32_t before) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  for (;;) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(pub.writer().handle(), &st) < 0) return false;
    if (st.total_count > before) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
}
uint32_t total_matched(dds::Publisher<phm_FeatureSample>& pub) {
  dds_publication_matched_status_t st{};
  (void)dds_get_publication_matched_status(pub.writer().handle(), &st);
  return st.total_count;
}

// AnomalyStatus samples of `actuator` until the one for `last_test_id` arrived.
std::vector<nlohmann::json> statuses_until(dds::Subscription<phm_AnomalyStatus>& sub, const TestBus& bus,
                                           const std::string& actuator, uint64_t last_test_id) {
  std::vector<nlohmann::json> mine;
  collect<phm_AnomalyStatus>(
      sub, 20s,
      [&](const std::vector<nlohmann::json>& got) {
        mine.clear();
        for (const auto& j : got)
          if (j.at("actuator_id") == actuator) mine.push_back(j);
        return !mine.empty() && mine.back().at("test_id").get<uint64_t>() == last_test_id;
      },
      bus.participant());
  return mine;
}

std::vector<std::string> service_args(const std::filesystem::path& dir, const std::string& instance,
                                      const std::filesystem::path& config) {
  return {"--instance",    instance,      "--state-dir", dir.string(),  "--config",
          config.string(), "--heartbeat", "0.2",         "--log-level", "warn"};
}

class AnomalyRestart : public ::testing::TestWithParam<std::string> {};

TEST_P(AnomalyRestart, SigkillMidSeriesEndsWithTheUndisturbedDetectionAndCountsNothingTwice) {
  const std::string kind = GetParam();
  const std::vector<Point> series = make_series(kind == "pf" ? 202 : 101);
  TestBus bus;
  const std::filesystem::path config = bus.dir() / "anomaly.json";
  std::ofstream(config) << nlohmann::json{{"feature", "f1"}, {"detector", {{"kind", kind}, {"seed", 7}}}}.dump();
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  dds::Subscription<phm_AnomalyStatus> anomaly(bus.participant());

  // Undisturbed reference run (its own state directory, its own actuator id).
  std::map<uint64_t, nlohmann::json> reference;
  {
    const std::filesystem::path dir = bus.dir() / "ref";
    std::filesystem::create_directories(dir);
    dds::Publisher<phm_FeatureSample> pub(bus.participant());
    const uint32_t before = total_matched(pub);
    ChildProcess& ref = bus.start("phm-anomaly", service_args(dir, "ref", config));
    ASSERT_TRUE(wait_active(status, bus, "ref", ref.pid()));
    ASSERT_TRUE(wait_new_match(pub, before));
    for (const Point& p : series) pub.write(sample("ema_ref", p));
    const auto got = statuses_until(anomaly, bus, "ema_ref", series.back().test_id);
    ASSERT_EQ(got.size(), series.size());
    for (const auto& j : got) reference[j.at("test_id").get<uint64_t>()] = j;
    EXPECT_EQ(ref.stop(SIGTERM), std::optional<int>(0));
  }
  ASSERT_EQ(reference.size(), series.size());
  const nlohmann::json& ref_last = reference.at(series.back().test_id);
  // The series is a real test: the reference detects the step, after it and not before.
  ASSERT_TRUE(ref_last.at("detected").get<bool>()) << ref_last.dump();
  EXPECT_GE(ref_last.at("detection_flight_hours").get<double>(), series[kStep].flight_hours);
  EXPECT_FALSE(reference.at(series[kKillAfter - 1].test_id).at("detected").get<bool>());

  // Disturbed run: the same series on another actuator id, killed after kKillAfter features.
  const std::filesystem::path dir = bus.dir() / "rst";
  std::filesystem::create_directories(dir);
  dds::Publisher<phm_FeatureSample> pub(bus.participant());  // stays up: it replays to the restart
  uint32_t before = total_matched(pub);
  ChildProcess& first = bus.start("phm-anomaly", service_args(dir, "rst", config));
  ASSERT_TRUE(wait_active(status, bus, "rst", first.pid()));
  ASSERT_TRUE(wait_new_match(pub, before));
  for (std::size_t k = 0; k < kKillAfter; ++k) pub.write(sample("ema_rst", series[k]));
  const auto before_kill = statuses_until(anomaly, bus, "ema_rst", series[kKillAfter - 1].test_id);
  ASSERT_EQ(before_kill.size(), kKillAfter);
  // The store is written right after each status is published; give the last write time to commit.
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(first.stop(SIGKILL), std::optional<int>(128 + SIGKILL));

  before = total_matched(pub);
  ChildProcess& second = bus.start("phm-anomaly", service_args(dir, "rst", config));
  ASSERT_TRUE(wait_active(status, bus, "rst", second.pid()));
  ASSERT_TRUE(wait_new_match(pub, before));
  // The still-running writer replays its last kReplayDepth features (transient-local) to the restarted
  // reader, or all it wrote when that is fewer; let that finish before new data flow, so the replays
  // are really exercised.
  const uint64_t expected_replays = std::min<uint64_t>(dds::qos::kReplayDepth, kKillAfter);
  nlohmann::json replayed;
  collect<phm_ServiceStatus>(
      status, 10s,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j.at("instance") == "rst" && j.at("pid").get<pid_t>() == second.pid()) replayed = j;
        }
        return !replayed.is_null() && replayed.at("received").get<uint64_t>() >= expected_replays;
      },
      bus.participant());
  ASSERT_FALSE(replayed.is_null());
  EXPECT_EQ(replayed.at("received").get<uint64_t>(), expected_replays) << replayed.dump();
  EXPECT_EQ(replayed.at("published").get<uint64_t>(), 0u) << "a replayed feature was processed again";
  // An already processed feature sent again with a different value must change nothing.
  Point resent = series[kKillAfter - 3];
  resent.f1 = 1000.0;
  pub.write(sample("ema_rst", resent));
  for (std::size_t k = kKillAfter; k < series.size(); ++k) pub.write(sample("ema_rst", series[k]));
  const auto after = statuses_until(anomaly, bus, "ema_rst", series.back().test_id);

  // Exactly one status per remaining feature, none for the replayed or re-sent ones.
  ASSERT_EQ(after.size(), series.size() - kKillAfter);
  for (std::size_t k = 0; k < after.size(); ++k) {
    const nlohmann::json& got = after[k];
    const uint64_t id = got.at("test_id").get<uint64_t>();
    ASSERT_EQ(id, series[kKillAfter + k].test_id) << "status out of sequence (a replay counted twice?)";
    const nlohmann::json& want = reference.at(id);
    EXPECT_EQ(got.at("confidence"), want.at("confidence")) << "test id " << id;
    EXPECT_EQ(got.at("detected"), want.at("detected")) << "test id " << id;
    EXPECT_EQ(got.at("detection_flight_hours"), want.at("detection_flight_hours")) << "test id " << id;
  }
  const nlohmann::json& last = after.back();
  EXPECT_TRUE(last.at("detected").get<bool>());
  EXPECT_EQ(last.at("detection_flight_hours"), ref_last.at("detection_flight_hours"));
  // Nothing more arrives (no late duplicate).
  const auto extra = collect<phm_AnomalyStatus>(
      anomaly, 500ms, [](const auto&) { return false; }, bus.participant());
  EXPECT_TRUE(extra.empty()) << extra.size() << " unexpected statuses, first " << extra.front().dump();
  // The restarted service did receive the writer's transient-local replays of what it had processed
  // (at least one per remaining feature, the re-sent one and kReplayDepth replays), and published
  // only the new statuses: the replays were dropped by the store, not lost on the way.
  const std::size_t fresh = series.size() - kKillAfter;
  nlohmann::json counted;
  collect<phm_ServiceStatus>(
      status, 10s,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j.at("instance") == "rst" && j.at("pid").get<pid_t>() == second.pid()) counted = j;
        }
        return !counted.is_null() && counted.at("published").get<uint64_t>() >= fresh &&
               counted.at("received").get<uint64_t>() >= fresh + 1 + expected_replays;
      },
      bus.participant());
  ASSERT_FALSE(counted.is_null());
  EXPECT_GE(counted.at("received").get<uint64_t>(), fresh + 1 + expected_replays) << counted.dump();
  EXPECT_EQ(counted.at("published").get<uint64_t>(), fresh) << counted.dump();
  std::printf("restarted service: %s\n", counted.dump().c_str());
  EXPECT_EQ(second.stop(SIGTERM), std::optional<int>(0));
}

INSTANTIATE_TEST_SUITE_P(BothDetectors, AnomalyRestart, ::testing::Values("data", "pf"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace phm::testing
