// feature_malformed_windows_test.cpp: phm-feature as a real process on loopback DDS, fed by this test
// process with every class of malformed window of docs/services/feature.md interleaved with valid
// monitored and opposing windows. Afterwards the service still answers, the ServiceStatus counts match
// (received = every window sent, rejected = every malformed one), and features appear exactly for the
// valid monitored windows. Assertions are on DDS samples only. A second test restarts it on its state:
// the test ids survive, and an older state directory (one JSON document) is moved to one row per actuator.
#include "../integration/harness.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/common/state_store.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <thread>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

using Window = TestWindow;

// The newest ServiceStatus of phm-feature/<instance> seen so far that satisfies `pred`.
bool wait_status(dds::Subscription<phm_ServiceStatus>& sub, const TestBus& bus, const std::string& instance,
                 std::chrono::milliseconds timeout, const std::function<bool(const nlohmann::json&)>& pred,
                 nlohmann::json* last = nullptr) {
  bool ok = false;
  collect<phm_ServiceStatus>(
      sub, timeout,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j.at("service") == "phm-feature" && j.at("instance") == instance) {
            if (last) *last = j;
            if (pred(j)) ok = true;
          }
        }
        return ok;
      },
      bus.participant());
  return ok;
}

TEST(FeatureService, RejectsEveryMalformedWindowCountsThemAndKeepsAnswering) {
  TestBus bus;
  const std::filesystem::path config = bus.dir() / "feature.json";
  std::ofstream(config) << R"({"max_samples": 256, "min_samples": 16})";
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  dds::Subscription<phm_FeatureSample> features(bus.participant());
  dds::Publisher<phm_PhaseCurrentWindow> windows(bus.participant());
  bus.start("phm-feature", {"--instance", "fit", "--config", config.string(), "--heartbeat", "0.1", "--state-dir",
                            bus.dir().string(), "--log-level", "warn"});
  ASSERT_TRUE(wait_status(status, bus, "fit", 15s, [](const nlohmann::json& j) {
    return j.at("state") == static_cast<int>(phm_ACTIVE);
  })) << "phm-feature never became active";
  const auto match_deadline = std::chrono::steady_clock::now() + 10s;
  while (windows.writer().matched_readers() < 1 && std::chrono::steady_clock::now() < match_deadline) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(windows.writer().matched_readers(), 1u);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Window> sent;
  std::set<uint64_t> expected_features;  // test ids of ema_it1 that must give a feature
  std::size_t malformed = 0;
  auto good = [&](Window w) {
    expected_features.insert(w.test_id);
    sent.push_back(std::move(w));
  };
  auto bad = [&](Window w) {
    ++malformed;
    sent.push_back(std::move(w));
  };

  // Every malformed window of a content class carries a fresh test id above all valid ones: were it
  // wrongly accepted, it would publish a feature of its own and make the later valid windows out of
  // order, so both the feature set and the counts below would differ.
  good(valid_window(1));
  {  // NaN in a current
    Window w = valid_window(51);
    w.i[1][17] = nan;
    bad(w);
  }
  good(valid_window(2));
  {  // infinity in a voltage
    Window w = valid_window(52);
    w.v[2][3] = -inf;
    bad(w);
  }
  {  // an opposing window: no feature and no rejection
    Window w = valid_window(3);
    w.role = phm_ROLE_OPPOSING;
    sent.push_back(w);
  }
  {  // unequal phase lengths
    Window w = valid_window(53);
    w.i[2].pop_back();
    bad(w);
  }
  bad(valid_window(54, 10));   // too few samples (< 16)
  bad(valid_window(55, 300));  // too many samples (> max_samples 256 from the config file)
  {                            // zero sample rate
    Window w = valid_window(56);
    w.sample_rate_hz = 0.0;
    bad(w);
  }
  {  // negative sample rate
    Window w = valid_window(57);
    w.sample_rate_hz = -10000.0;
    bad(w);
  }
  {  // empty actuator id
    Window w = valid_window(58);
    w.actuator = "";
    bad(w);
  }
  {  // voltages of the wrong length
    Window w = valid_window(59);
    for (auto& v : w.v) v.resize(100);
    bad(w);
  }
  good(valid_window(3));
  bad(valid_window(3));  // repeated test id
  bad(valid_window(1));  // out-of-order test id
  {                      // an opposing window of the partner actuator
    Window w = valid_window(4);
    w.actuator = "ema_it2";
    w.role = phm_ROLE_OPPOSING;
    sent.push_back(w);
  }
  good(valid_window(5));
  // After all of that the service still answers.
  good(valid_window(6, 256, 1.10));

  for (const Window& w : sent) windows.write(w.to_sample());

  const std::vector<nlohmann::json> got = collect<phm_FeatureSample>(
      features, 15s,
      [&](const auto& v) {
        for (const auto& j : v)
          if (j.at("actuator_id") == "ema_it1" && j.at("test_id") == 6) return true;
        return false;
      },
      bus.participant());
  // The last window's feature arrived; the service handles the windows in order, so everything before
  // it has been handled. Nothing else may still be on its way.
  std::vector<nlohmann::json> all = got;
  const auto late = collect<phm_FeatureSample>(
      features, 500ms, [](const auto&) { return false; }, bus.participant());
  all.insert(all.end(), late.begin(), late.end());

  std::multiset<uint64_t> feature_ids;
  for (const auto& j : all) {
    EXPECT_EQ(j.at("actuator_id"), "ema_it1") << "a feature for another actuator: " << j.dump();
    feature_ids.insert(j.at("test_id").get<uint64_t>());
    EXPECT_GT(j.at("f1").get<double>(), 5.0) << j.dump();
    EXPECT_TRUE(j.at("neg_seq_ratio").is_number()) << j.dump();
  }
  EXPECT_EQ(feature_ids, std::multiset<uint64_t>(expected_features.begin(), expected_features.end()));
  // The imbalanced last window reads as more asymmetric than the first (the features are real).
  double nsr_1 = 0.0, nsr_6 = 0.0;
  for (const auto& j : all) {
    if (j.at("test_id") == 1) nsr_1 = j.at("neg_seq_ratio").get<double>();
    if (j.at("test_id") == 6) nsr_6 = j.at("neg_seq_ratio").get<double>();
  }
  EXPECT_GT(nsr_6, 2.0 * nsr_1);

  nlohmann::json last;
  const bool counted = wait_status(
      status, bus, "fit", 10s, [&](const nlohmann::json& j) { return j.at("received").get<uint64_t>() >= sent.size(); },
      &last);
  ASSERT_TRUE(counted) << "last status: " << last.dump();
  EXPECT_EQ(last.at("received").get<uint64_t>(), sent.size()) << last.dump();
  EXPECT_EQ(last.at("rejected").get<uint64_t>(), malformed) << last.dump();
  EXPECT_EQ(last.at("published").get<uint64_t>(), expected_features.size()) << last.dump();
  EXPECT_EQ(malformed, 11u);
}

// The (actuator, test id) of every feature arriving within `timeout` after `expected` have all arrived.
std::set<std::pair<std::string, uint64_t>> features_after(dds::Subscription<phm_FeatureSample>& sub, const TestBus& bus,
                                                          const std::set<std::pair<std::string, uint64_t>>& expected) {
  std::set<std::pair<std::string, uint64_t>> seen;
  auto add = [&](const std::vector<nlohmann::json>& v) {
    for (const auto& j : v) seen.emplace(j.at("actuator_id").get<std::string>(), j.at("test_id").get<uint64_t>());
  };
  add(collect<phm_FeatureSample>(
      sub, 15s,
      [&](const std::vector<nlohmann::json>& v) {
        std::size_t found = 0;
        for (const auto& j : v)
          found += expected.count({j.at("actuator_id").get<std::string>(), j.at("test_id").get<uint64_t>()});
        return found >= expected.size();
      },
      bus.participant()));
  add(collect<phm_FeatureSample>(
      sub, 500ms, [](const auto&) { return false; }, bus.participant()));
  return seen;
}

// The last test id of every actuator survives a restart, and a state directory of an older build, with
// the ids in one JSON document, is moved to one row per actuator: repeated and older ids stay rejected
// across the move and across the restart. A corrupt row is quarantined (counted, named, kept aside): the
// service runs and that actuator starts afresh.
TEST(FeatureService, TestIdsSurviveARestartAndAnOlderStateIsMovedToRows) {
  TestBus bus;
  const std::filesystem::path dir = bus.dir() / "state";
  std::filesystem::create_directories(dir);
  {
    state::StateStore store(dir / "feature.db");
    store.put("feature", "test_id_tracker",
              R"({"version":1,"max_actuators":1024,"last_test_id":{"ema_it1":5,"ema_it3":9}})");
  }
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  dds::Subscription<phm_FeatureSample> features(bus.participant());
  dds::Publisher<phm_PhaseCurrentWindow> windows(bus.participant());
  auto window = [](const std::string& actuator, uint64_t test_id) {
    Window w = valid_window(test_id);
    w.actuator = actuator;
    return w;
  };
  // Starts phm-feature and waits until this process (its pid) is active and matched by the writer.
  auto start = [&]() -> ChildProcess& {
    ChildProcess& c = bus.start("phm-feature", {"--instance", "rst", "--heartbeat", "0.1", "--state-dir", dir.string(),
                                                "--log-level", "info"});
    const auto pid = static_cast<uint64_t>(c.pid());
    EXPECT_TRUE(wait_status(status, bus, "rst", 15s, [&](const nlohmann::json& j) {
      return j.at("pid").get<uint64_t>() == pid && j.at("state") == static_cast<int>(phm_ACTIVE);
    })) << "phm-feature never became active";
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (windows.writer().matched_readers() < 1 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_GE(windows.writer().matched_readers(), 1u);
    return c;
  };
  auto rejected_by = [&](const ChildProcess& c, uint64_t n) {
    nlohmann::json last;
    const auto pid = static_cast<uint64_t>(c.pid());
    const bool ok = wait_status(
        status, bus, "rst", 10s,
        [&](const nlohmann::json& j) {
          return j.at("pid").get<uint64_t>() == pid && j.at("rejected").get<uint64_t>() >= n;
        },
        &last);
    EXPECT_TRUE(ok) << "last status: " << last.dump();
    return last.at("rejected").get<uint64_t>();
  };

  // 1. On the older state: its ids hold (5 and 9 repeated, 4 older), new ones continue from them.
  ChildProcess& first = start();
  for (const Window& w : {window("ema_it1", 5), window("ema_it1", 4), window("ema_it1", 6), window("ema_it3", 9),
                          window("ema_it3", 10), window("ema_it4", 1)}) {
    windows.write(w.to_sample());
  }
  const std::set<std::pair<std::string, uint64_t>> expected1{{"ema_it1", 6}, {"ema_it3", 10}, {"ema_it4", 1}};
  EXPECT_EQ(features_after(features, bus, expected1), expected1);
  EXPECT_EQ(rejected_by(first, 3), 3u);
  ASSERT_EQ(first.stop(), std::optional<int>(0)) << first.log();
  {
    state::StateStore store(dir / "feature.db");
    EXPECT_FALSE(store.get("feature", "test_id_tracker").has_value()) << "the older document is still there";
    using Rows = std::set<std::pair<std::string, std::string>>;
    const auto list = store.list("feature/last_test_id");
    const Rows rows(list.begin(), list.end());
    const Rows expected{{"ema_it1", "6"}, {"ema_it3", "10"}, {"ema_it4", "1"}};
    EXPECT_EQ(rows, expected);
  }

  // 2. After a restart on the rows: the ids of the first run hold (its windows, replayed to the new
  // reader, are skipped as already accounted for, and their repeats written now are rejected).
  ChildProcess& second = start();
  for (const Window& w : {window("ema_it1", 6), window("ema_it3", 10), window("ema_it4", 1), window("ema_it1", 7)}) {
    windows.write(w.to_sample());
  }
  const std::set<std::pair<std::string, uint64_t>> expected2{{"ema_it1", 7}};
  EXPECT_EQ(features_after(features, bus, expected2), expected2);
  EXPECT_EQ(rejected_by(second, 3), 3u);
  ASSERT_EQ(second.stop(), std::optional<int>(0)) << second.log();

  // 3. A corrupt row is quarantined, not a restart loop: the service runs, counts it in its heartbeat
  // naming the actuator, moves the row to the quarantine table and keeps the other actuators' ids. The
  // quarantined actuator starts without its last id, so its windows replayed to the new reader (9 and
  // 10) are processed and published again, as after a crash between publishing and recording (the
  // consumers recognise them by (actuator, test id)); then its id is 10 again. ema_it1's stay skipped.
  {
    state::StateStore store(dir / "feature.db");
    EXPECT_EQ(store.get("feature/last_test_id", "ema_it1"), std::optional<std::string>("7"));
    store.put("feature/last_test_id", "ema_it3", "1O");
  }
  ChildProcess& third = start();
  nlohmann::json last;
  const auto third_pid = static_cast<uint64_t>(third.pid());
  ASSERT_TRUE(wait_status(
      status, bus, "rst", 10s,
      [&](const nlohmann::json& j) {
        return j.at("pid").get<uint64_t>() == third_pid && j.at("rejected").get<uint64_t>() >= 1;
      },
      &last))
      << "last status: " << last.dump();
  EXPECT_EQ(last.at("rejected").get<uint64_t>(), 1u);
  const std::string why = last.at("last_rejection").get<std::string>();
  EXPECT_NE(why.find("corrupt_state"), std::string::npos) << why;
  EXPECT_NE(why.find("ema_it3"), std::string::npos) << why;
  const std::set<std::pair<std::string, uint64_t>> expected3{{"ema_it3", 9}, {"ema_it3", 10}};
  EXPECT_EQ(features_after(features, bus, expected3), expected3);
  windows.write(window("ema_it1", 7).to_sample());  // still a repeat: ema_it1 kept its id
  EXPECT_EQ(rejected_by(third, 2), 2u);
  {
    const state::StateStore store(dir / "feature.db");
    const auto quarantined = store.quarantined("feature/last_test_id");
    ASSERT_EQ(quarantined.size(), 1u);
    EXPECT_EQ(quarantined[0].first, "ema_it3");
    EXPECT_EQ(store.get("feature/last_test_id", "ema_it3"), std::optional<std::string>("10"));
    EXPECT_EQ(store.get("feature/last_test_id", "ema_it1"), std::optional<std::string>("7"));
  }
  ASSERT_EQ(third.stop(), std::optional<int>(0)) << third.log();
}

}  // namespace
}  // namespace phm::testing
