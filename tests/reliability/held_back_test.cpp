// held_back_test.cpp: issue 9, a consumer that stops acknowledging for a while. phm-feature (its window
// reader bounded, as by default) and phm-anomaly run as real processes on loopback DDS. phm-anomaly is
// stopped with SIGSTOP while this process publishes kWindows small windows as fast as phm-feature takes
// them, then continued. Every participant's lease is 60 s here, so everyone stays matched, as with a
// consumer starved of CPU for a while.
//  - As shipped (--max-unacked-kib 16384): phm-feature publishes every feature while phm-anomaly is
//    stopped (this process's own reader gets them all), and once continued phm-anomaly publishes a
//    status for every one of them. Nothing waits, nothing is lost, nobody exits.
//  - With a writer history smaller than the stall's backlog (--max-unacked-kib 64, fixed): phm-feature's
//    write waits for phm-anomaly, its window reader fills, and Cyclone 0.10's receive thread stops
//    inside the delivery to that full reader, so the acknowledgements phm-anomaly sends once continued
//    are never processed. phm-feature stays held back until --max-held-back and exits 75 for a restart
//    (docs/reliability.md, "Bounded readers"). Cyclone's own adaptive default (30 kB, grown towards
//    500 kB when a write finds it reached) ends the same way once grown; the flood of all inputs
//    reached it.
//    This second test fails if that deadlock ever stops happening (a Cyclone that handles
//    acknowledgements apart from delivery): then the first test's setting is no longer needed.
#include "../integration/harness.hpp"

#include <signal.h>

#include <atomic>
#include <fstream>
#include <set>
#include <thread>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

// 12,000 features are about 1.2 MB of unacknowledged samples: far more than 64 KiB, well within 16 MiB.
constexpr uint64_t kWindows = 12000;
constexpr std::size_t kSamples = 64;  // per channel: 2.3 kB a window

class HeldBack : public ::testing::Test {
 protected:
  // Starts both services (phm-feature with `feature_args` added) and checks the chain with one window.
  void start(const std::vector<std::string>& feature_args) {
    const std::filesystem::path config = bus.dir() / "feature.json";
    std::ofstream(config) << R"({"min_samples": 16, "max_queued_windows": 16})";
    std::filesystem::create_directories(bus.dir() / "f");
    std::filesystem::create_directories(bus.dir() / "a");
    std::vector<std::string> fa{"--instance",  "hb",  "--config",    config.string(),
                                "--heartbeat", "0.2", "--state-dir", (bus.dir() / "f").string(),
                                "--log-level", "warn"};
    fa.insert(fa.end(), feature_args.begin(), feature_args.end());
    feature = &bus.start("phm-feature", fa);
    anomaly = &bus.start("phm-anomaly", {"--instance", "hb", "--heartbeat", "0.2", "--state-dir",
                                         (bus.dir() / "a").string(), "--log-level", "warn"});
    ASSERT_EQ(active_services(status, "hb", 2, 20s, bus.participant()).size(), 2u) << "not both services became active";
    const auto match_deadline = std::chrono::steady_clock::now() + 10s;
    while (windows.writer().matched_readers() < 1 && std::chrono::steady_clock::now() < match_deadline) {
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_GE(windows.writer().matched_readers(), 1u);
    windows.write(valid_window(1, kSamples).to_sample());
    ASSERT_EQ(collect_n<phm_FeatureSample>(features, 1, 15s, bus.participant()).size(), 1u);
    ASSERT_EQ(collect_n<phm_AnomalyStatus>(statuses, 1, 15s, bus.participant()).size(), 1u);
  }

  // Writes windows 2 .. kWindows + 1, retrying a write the transport holds back, until all are written,
  // `stop` is set or `deadline` passes; returns how many were written.
  uint64_t publish_windows(const std::atomic<bool>& stop, std::chrono::steady_clock::time_point deadline) {
    uint64_t written = 0;
    TestWindow w = valid_window(0, kSamples);
    for (uint64_t id = 2; id <= kWindows + 1 && !stop && std::chrono::steady_clock::now() < deadline;) {
      w.test_id = id;
      w.flight_hours = 1.5 * static_cast<double>(id);
      try {
        windows.write(w.to_sample());
        ++written;
        ++id;
      } catch (const dds::DdsError& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT) throw;
      }
    }
    return written;
  }

  void TearDown() override {
    if (anomaly && anomaly->running()) ::kill(anomaly->pid(), SIGCONT);
    dump_logs_on_failure(bus);
  }

  // Every participant (both services and this process) with a lease that outlasts the stop: with the
  // loopback config's 2 s, the continued phm-anomaly could declare its peers dead before it reads their
  // queued announcements, and rematch them (a replay, then samples beyond its depth missing).
  TestBus bus{dds_config_uri() + ",<Discovery><LeaseDuration>60s</LeaseDuration></Discovery>"};
  dds::Subscription<phm_ServiceStatus> status{bus.participant()};
  dds::Subscription<phm_FeatureSample> features{bus.participant()};
  dds::Subscription<phm_AnomalyStatus> statuses{bus.participant()};
  dds::Publisher<phm_PhaseCurrentWindow> windows{bus.participant()};
  ChildProcess* feature = nullptr;
  ChildProcess* anomaly = nullptr;
};

std::set<uint64_t> test_ids(const std::vector<nlohmann::json>& samples) {
  std::set<uint64_t> ids;
  for (const auto& j : samples) ids.insert(j.at("test_id").get<uint64_t>());
  return ids;
}

TEST_F(HeldBack, AStoppedConsumerHoldsNothingBackAndLosesNothing) {
  ASSERT_NO_FATAL_FAILURE(start({"--max-held-back", "30"}));
  ASSERT_EQ(::kill(anomaly->pid(), SIGSTOP), 0);
  const std::atomic<bool> never{false};
  EXPECT_EQ(publish_windows(never, std::chrono::steady_clock::now() + 60s), kWindows);
  // Every feature while phm-anomaly is still stopped: phm-feature did not wait for it.
  const auto got = collect_n<phm_FeatureSample>(features, kWindows, 60s, bus.participant());
  EXPECT_EQ(got.size(), kWindows);
  EXPECT_EQ(test_ids(got).size(), kWindows);
  ASSERT_TRUE(feature->running());
  ASSERT_EQ(::kill(anomaly->pid(), SIGCONT), 0);
  // phm-anomaly catches up: a status for every feature, none twice.
  const auto st = collect_n<phm_AnomalyStatus>(statuses, kWindows, 90s, bus.participant());
  EXPECT_EQ(st.size(), kWindows);
  EXPECT_EQ(test_ids(st).size(), kWindows);
  EXPECT_TRUE(feature->running());
  EXPECT_TRUE(anomaly->running());
}

TEST_F(HeldBack, WithASmallWriterHistoryTheStallEndsInExit75) {
  ASSERT_NO_FATAL_FAILURE(start({"--max-unacked-kib", "64", "--max-held-back", "20"}));
  ASSERT_EQ(::kill(anomaly->pid(), SIGSTOP), 0);
  // The windows keep coming (phm-feature's window reader stays full) until phm-feature has exited.
  std::atomic<bool> stop{false};
  std::thread writer([&] { publish_windows(stop, std::chrono::steady_clock::now() + 120s); });
  // Wait until the features stop: phm-feature's write waits for phm-anomaly.
  std::size_t seen = 0;
  auto last_new = std::chrono::steady_clock::now();
  collect<phm_FeatureSample>(
      features, 30s,
      [&](const std::vector<nlohmann::json>& got) {
        if (got.size() != seen) {
          seen = got.size();
          last_new = std::chrono::steady_clock::now();
        }
        return std::chrono::steady_clock::now() - last_new > 3s;
      },
      bus.participant());
  EXPECT_LT(seen, kWindows) << "phm-feature's writer never waited";
  // Continued a few seconds after phm-feature's first wait: from here phm-feature would get through the
  // remaining windows in seconds if the acknowledgements were processed.
  ASSERT_EQ(::kill(anomaly->pid(), SIGCONT), 0);
  const std::optional<int> rc = feature->wait(60s);
  stop = true;
  writer.join();
  EXPECT_EQ(rc, std::optional<int>(75)) << "phm-feature did not exit 75 for a restart";
  seen += collect<phm_FeatureSample>(
              features, 1s, [](const auto&) { return false; }, bus.participant())
              .size();
  EXPECT_LT(seen, kWindows) << "phm-feature got through the backlog once phm-anomaly was continued";
}

}  // namespace
}  // namespace phm::testing
