// services_lifecycle_test.cpp: the six executables on one bus, their heartbeats, clean shutdown on
// SIGTERM within a second, and the exit-code contract (0 ok, 1 runtime failure, 78 configuration).
#include "harness.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/common/state_store.hpp"

#include <signal.h>

#include <fstream>
#include <functional>
#include <optional>
#include <set>

namespace phm::testing {
namespace {

struct Spec {
  std::string exe;
  std::vector<std::string> args;
  std::string service;
  std::string instance;
};

std::vector<Spec> all_six(const std::filesystem::path& dir) {
  return {
      {"phm-ema-sim", {"--actuator", "ema_l1", "--surface", "aileron_l"}, "phm-ema-sim", "ema_l1"},
      {"phm-ema-sim", {"--actuator", "ema_l2", "--surface", "aileron_l"}, "phm-ema-sim", "ema_l2"},
      // --sim-wait long enough that the sequencer waits for commands to make sense, not for this test
      {"phm-sequencer",
       {"--surface", "aileron_l", "--actuators", "ema_l1", "ema_l2", "--hours", "100000", "--rate", "0.001",
        "--state-dir", dir.string()},
       "phm-sequencer",
       "aileron_l"},
      {"phm-feature", {"--instance", "it", "--state-dir", dir.string()}, "phm-feature", "it"},
      {"phm-anomaly", {"--instance", "it", "--state-dir", dir.string()}, "phm-anomaly", "it"},
      {"phm-prognostics", {"--instance", "it", "--state-dir", dir.string()}, "phm-prognostics", "it"},
      {"phm-watch", {"--instance", "it", "--log-level", "warn"}, "phm-watch", "it"},
  };
}

TEST(Services, AllDiscoverEachOtherAndStopCleanlyOnSigterm) {
  TestBus bus;
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  const auto specs = all_six(bus.dir());
  std::vector<ChildProcess*> procs;
  for (const Spec& s : specs) procs.push_back(&bus.start(s.exe, s.args));

  // Every service announces itself ACTIVE on phm_service_status.
  std::set<std::pair<std::string, std::string>> wanted;
  for (const Spec& s : specs) wanted.insert({s.service, s.instance});
  std::set<std::pair<std::string, std::string>> active;
  collect<phm_ServiceStatus>(
      status, std::chrono::seconds(15),
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j.at("state") == static_cast<int>(phm_ACTIVE))
            active.insert({j.at("service").get<std::string>(), j.at("instance").get<std::string>()});
        }
        return std::includes(active.begin(), active.end(), wanted.begin(), wanted.end());
      },
      bus.participant());
  for (const auto& w : wanted) EXPECT_TRUE(active.count(w)) << w.first << "/" << w.second << " never became active";

  // phm-watch --services lists what it sees on the bus (its own output format, checked as JSON).
  ChildProcess& lister = bus.start("phm-watch", {"--services", "--json", "--wait", "3", "--log-level", "warn"});
  ASSERT_EQ(lister.wait(std::chrono::seconds(10)), std::optional<int>(0));
  const nlohmann::json listed = nlohmann::json::parse(lister.log());
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& s : listed.at("services"))
    seen.insert({s.at("service").get<std::string>(), s.at("instance").get<std::string>()});
  for (const auto& w : wanted) EXPECT_TRUE(seen.count(w)) << "phm-watch --services does not list " << w.first;

  // SIGTERM: each exits 0 within a second.
  for (ChildProcess* p : procs) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<int> rc = p->stop(SIGTERM, std::chrono::milliseconds(1000));
    EXPECT_EQ(rc, std::optional<int>(0)) << p->name() << " did not exit 0 within 1 s of SIGTERM";
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000)) << p->name();
  }
}

TEST(Services, SigintAlsoStopsCleanly) {
  TestBus bus;
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  ChildProcess& p = bus.start("phm-feature", {"--instance", "sigint"});
  const auto got = collect<phm_ServiceStatus>(
      status, std::chrono::seconds(10),
      [](const auto& v) {
        for (const auto& j : v)
          if (j.at("instance") == "sigint" && j.at("state") == static_cast<int>(phm_ACTIVE)) return true;
        return false;
      },
      bus.participant());
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(p.stop(SIGINT, std::chrono::milliseconds(1000)), std::optional<int>(0));
}

// A SIGUSR1 from outside means nothing to a service: it keeps running, and a SIGTERM afterwards still
// stops it cleanly within a second (the signal thread is woken for its end by a descriptor of its
// own, not by a signal anyone can send).
TEST(Services, AnOutsideSigusr1NeitherKillsNorDisablesShutdown) {
  TestBus bus;
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  ChildProcess& p = bus.start("phm-feature", {"--instance", "usr1"});
  const auto got = collect<phm_ServiceStatus>(
      status, std::chrono::seconds(10),
      [](const auto& v) {
        for (const auto& j : v)
          if (j.at("instance") == "usr1" && j.at("state") == static_cast<int>(phm_ACTIVE)) return true;
        return false;
      },
      bus.participant());
  ASSERT_FALSE(got.empty());
  ASSERT_EQ(::kill(p.pid(), SIGUSR1), 0);
  ASSERT_EQ(::kill(p.pid(), SIGUSR2), 0);
  // Still alive and still beating after the user signals.
  const auto beats = collect<phm_ServiceStatus>(
      status, std::chrono::seconds(5),
      [](const auto& v) {
        int n = 0;
        for (const auto& j : v) n += j.at("instance") == "usr1";
        return n >= 2;
      },
      bus.participant());
  EXPECT_TRUE(p.running()) << "phm-feature died of SIGUSR1";
  EXPECT_GE(beats.size(), 2u);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(p.stop(SIGTERM, std::chrono::milliseconds(1000)), std::optional<int>(0))
      << "phm-feature did not exit 0 within 1 s of a SIGTERM that followed a SIGUSR1";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000));
}

// A state row that cannot be read back is quarantined, not a restart loop: phm-anomaly starts, names
// the actuator in its heartbeat's rejection (counted), moves the row to the store's quarantine table,
// keeps the other actuators' history and starts the bad one afresh.
TEST(Services, ACorruptStateRowIsQuarantinedAndTheServiceRuns) {
  TestBus bus;
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  dds::Subscription<phm_AnomalyStatus> anomaly(bus.participant());
  dds::Publisher<phm_FeatureSample> features(bus.participant());
  const std::vector<std::string> args{"--instance", "quar", "--state-dir", bus.dir().string(), "--heartbeat", "0.2"};
  const auto feature = [](const std::string& actuator, uint64_t test_id) {
    phm_FeatureSample f{};
    idl::set_string(f.actuator_id, actuator);
    f.test_id = test_id;
    f.flight_hours = static_cast<double>(test_id);
    f.fv = 0.01;
    return f;
  };
  const auto status_of = [&](const std::function<bool(const nlohmann::json&)>& done) {
    const auto got = collect<phm_ServiceStatus>(
        status, std::chrono::seconds(15),
        [&](const auto& v) {
          for (const auto& j : v)
            if (j.at("instance") == "quar" && done(j)) return true;
          return false;
        },
        bus.participant());
    for (const auto& j : got)
      if (j.at("instance") == "quar" && done(j)) return std::optional<nlohmann::json>(j);
    return std::optional<nlohmann::json>();
  };
  const auto active = [](const nlohmann::json& j) { return j.at("state") == static_cast<int>(phm_ACTIVE); };
  {
    ChildProcess& first = bus.start("phm-anomaly", args);
    ASSERT_TRUE(status_of(active));
    for (const char* a : {"ema_q1", "ema_q2"}) features.write(feature(a, 1));
    ASSERT_EQ(collect_n(anomaly, 2, std::chrono::seconds(15), bus.participant()).size(), 2u);
    ASSERT_EQ(first.stop(SIGTERM), std::optional<int>(0));
  }
  const std::filesystem::path db = bus.dir() / "anomaly.db";
  {
    state::StateStore store(db);
    ASSERT_TRUE(store.get("anomaly", "ema_q1").has_value());
    ASSERT_TRUE(store.get("anomaly", "ema_q2").has_value());
    store.put("anomaly", "ema_q1", "{\"detector\": ");  // a torn row
  }
  ChildProcess& second = bus.start("phm-anomaly", args);
  const std::optional<nlohmann::json> up = status_of(
      [&](const nlohmann::json& j) { return active(j) && j.at("rejected") == 1; });
  ASSERT_TRUE(up) << "phm-anomaly did not come up with one rejection";
  const std::string why = up->at("last_rejection").get<std::string>();
  EXPECT_NE(why.find("corrupt_state"), std::string::npos) << why;
  EXPECT_NE(why.find("ema_q1"), std::string::npos) << why;
  EXPECT_TRUE(second.running());
  {
    const state::StateStore store(db);
    const auto quarantined = store.quarantined("anomaly");
    ASSERT_EQ(quarantined.size(), 1u);
    EXPECT_EQ(quarantined[0].first, "ema_q1");
    EXPECT_FALSE(store.get("anomaly", "ema_q1").has_value());
    EXPECT_TRUE(store.get("anomaly", "ema_q2").has_value());
  }
  // ema_q2 kept its history (test 1 again is out of order); ema_q1 starts afresh and is processed.
  features.write(feature("ema_q2", 1));
  features.write(feature("ema_q1", 2));
  const auto after = collect<phm_AnomalyStatus>(
      anomaly, std::chrono::seconds(15),
      [](const auto& v) {
        for (const auto& j : v)
          if (j.at("actuator_id") == "ema_q1" && j.at("test_id") == 2) return true;
        return false;
      },
      bus.participant());
  bool q1 = false;
  for (const auto& j : after) {
    q1 |= j.at("actuator_id") == "ema_q1" && j.at("test_id") == 2;
    EXPECT_FALSE(j.at("actuator_id") == "ema_q2" && j.at("test_id") == 1) << "ema_q2's test 1 processed twice";
  }
  EXPECT_TRUE(q1) << "no output for ema_q1 after its row was quarantined";
  EXPECT_TRUE(status_of([](const nlohmann::json& j) {
    return j.at("rejected") == 2 &&
           j.at("last_rejection").get<std::string>().find("repeated_test_id") != std::string::npos;
  })) << "ema_q2's repeated test 1 was not rejected";
  EXPECT_EQ(second.stop(SIGTERM), std::optional<int>(0));
}

TEST(Services, HeartbeatRepeatsAtTheConfiguredPeriod) {
  TestBus bus;
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  bus.start("phm-anomaly", {"--instance", "hb", "--heartbeat", "0.1"});
  const auto got = collect<phm_ServiceStatus>(
      status, std::chrono::seconds(10),
      [](const auto& v) {
        int n = 0;
        for (const auto& j : v) n += j.at("instance") == "hb" && j.at("state") == static_cast<int>(phm_ACTIVE);
        return n >= 5;
      },
      bus.participant());
  int beats = 0;
  for (const auto& j : got) beats += j.at("instance") == "hb";
  EXPECT_GE(beats, 5);
}

TEST(Services, ExitCodes) {
  TestBus bus;
  const std::filesystem::path bad = bus.dir() / "bad.json";
  std::ofstream(bad) << "{ \"feature\": ";  // truncated JSON
  const std::filesystem::path wrong = bus.dir() / "wrong.json";
  std::ofstream(wrong) << R"({"feature": "no_such_feature"})";
  for (const std::string exe :
       {"phm-ema-sim", "phm-sequencer", "phm-feature", "phm-anomaly", "phm-prognostics", "phm-watch"}) {
    ChildProcess& help = bus.start(exe, {"--help"});
    EXPECT_EQ(help.wait(std::chrono::seconds(5)), std::optional<int>(0)) << exe << " --help";
    std::vector<std::string> args{"--config", bad.string()};
    if (exe == "phm-ema-sim") args.insert(args.end(), {"--actuator", "a1", "--surface", "s1"});
    ChildProcess& c = bus.start(exe, args);
    EXPECT_EQ(c.wait(std::chrono::seconds(5)), std::optional<int>(78)) << exe << " with a malformed config file";
    ChildProcess& typo = bus.start(exe, {"--no-such-option"});
    EXPECT_EQ(typo.wait(std::chrono::seconds(5)), std::optional<int>(78)) << exe << " with an unknown option";
    ChildProcess& missing = bus.start(exe, {"--config", (bus.dir() / "absent.json").string()});
    EXPECT_EQ(missing.wait(std::chrono::seconds(5)), std::optional<int>(78)) << exe << " with a missing config file";
  }
  for (const std::string exe : {"phm-anomaly", "phm-prognostics"}) {
    ChildProcess& c = bus.start(exe, {"--config", wrong.string()});
    EXPECT_EQ(c.wait(std::chrono::seconds(5)), std::optional<int>(78)) << exe << " with an unknown feature";
  }
  // The exposure model's thermal and climate settings: a bad one exits 78 and names its key.
  const std::pair<const char*, const char*> exposure_errors[] = {
      {R"({"model": "exposure", "exposure": {"climate": {"ground_min_c": 30, "ground_max_c": 10}}})",
       "exposure.climate.ground_min_c"},
      {R"({"model": "exposure", "exposure": {"climate": {"ground_mn_c": 3}}})",
       "exposure.climate.ground_mn_c: unknown key"},
      {R"({"model": "exposure", "exposure": {"thermal": {"conductance_w_per_k": -1}}})",
       "exposure.thermal.conductance_w_per_k"},
      {R"({"model": "exposure", "exposure": {"climate_file": "absent-climate.json"}})",
       "exposure.climate_file: cannot read"},
      {R"({"model": "hours"})", "model"},
  };
  int n = 0;
  for (const auto& [text, key] : exposure_errors) {
    // Over the deployed file (its fv threshold and health map), so that only the exposure setting is wrong.
    nlohmann::json j = nlohmann::json::parse(
        std::ifstream(std::string(PHM_SOURCE_DIR) + "/deploy/config/prognostics.json"));
    j.merge_patch(nlohmann::json::parse(text));
    const std::filesystem::path f = bus.dir() / ("exposure" + std::to_string(n++) + ".json");
    std::ofstream(f) << j.dump();
    ChildProcess& c = bus.start("phm-prognostics", {"--config", f.string()});
    EXPECT_EQ(c.wait(std::chrono::seconds(10)), std::optional<int>(78)) << text;
    EXPECT_NE(c.log().find(key), std::string::npos) << text << ": " << c.log();
  }
  ChildProcess& rate = bus.start("phm-sequencer", {"--rate", "fast"});
  EXPECT_EQ(rate.wait(std::chrono::seconds(5)), std::optional<int>(78));
  ChildProcess& level = bus.start("phm-feature", {"--log-level", "loud"});
  EXPECT_EQ(level.wait(std::chrono::seconds(5)), std::optional<int>(78));
}

}  // namespace
}  // namespace phm::testing
