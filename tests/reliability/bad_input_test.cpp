// bad_input_test.cpp: issue 9, "Bad input". phm-feature, phm-anomaly and phm-prognostics run as real
// processes on loopback DDS; phm-inject publishes every class of malformed sample on their input topics
// (phm_phase_currents, phm_feature, phm_anomaly), waits after each class until the services' heartbeats
// have accounted for it, and reports by how much each service's counters moved. Checked here, from that
// report and from this process's own view of phm_service_status and /proc:
//  - every class: each service received exactly what reached it (nothing lost, nothing counted twice),
//    rejected exactly the malformed samples the class holds for it (table below), published exactly
//    what the good samples give, and is still ACTIVE;
//  - the over-long strings never reach a service (the IDL bound discards them in the reader);
//  - a 10 s flood of every input topic at full rate: everything is processed, memory within a bound
//    that does not depend on how much was sent;
//  - afterwards a good window, feature and detection are still processed (a feature, statuses, RULs).
#include "../integration/harness.hpp"

#include <fstream>
#include <thread>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

struct Mem {
  uint64_t rss_kb = 0, hwm_kb = 0;
};

Mem memory_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  Mem m;
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") in >> m.rss_kb;
    if (key == "VmHWM:") in >> m.hwm_kb;
  }
  return m;
}

// Rejections each class must cause, per service (docs/reliability.md explains every number).
struct Expect {
  uint64_t feature_rejected, anomaly_rejected, prognostics_rejected;
};
const std::map<std::string, Expect> kExpected{
    // windows: NaN current, +inf voltage, -inf î, NaN and +inf sample rate, NaN and -inf flight hours;
    // features: NaN/±inf fv, NaN/+inf flight hours; statuses (prognostics only): NaN confidence, NaN
    // detection hours, +inf flight hours, -inf confidence.
    {"nan_inf", {7, 5, 5 + 4}},
    {"empty_sequences", {2, 0, 0}},
    {"mismatched_sequences", {4, 0, 0}},
    {"oversized_sequences", {2, 0, 0}},
    {"long_strings", {0, 0, 0}},  // discarded by the reader's type bound: never received
    // 5 ids not in allowed_actuators, an empty one, one with a space, one with control characters, on
    // each topic (prognostics reads two of them).
    {"unknown_actuators", {8, 8, 16}},
    // the same window/feature 3 times after the first; repeated non-detections are not malformed.
    {"repeated_test_ids", {3, 3, 3}},
    {"out_of_order_test_ids", {2, 2, 2}},
    // phm-feature keeps no clock and passes the window on; its feature and the two injected ones
    // (hours down, hours negative) are refused downstream.
    {"time_backwards", {0, 3, 3}},
    {"flood", {0, 0, 0}},
    {"good_after", {0, 0, 0}},
};

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::filesystem::path config = bus.dir() / "services.json";
    nlohmann::json allowed = nlohmann::json::array();
    for (int k = 0; k < 4; ++k) {
      allowed.push_back("inj_w" + std::to_string(k));
      allowed.push_back("inj_f" + std::to_string(k));
    }
    std::ofstream(config) << nlohmann::json{{"allowed_actuators", allowed}}.dump();
    for (const char* exe : {"phm-feature", "phm-anomaly", "phm-prognostics"}) {
      const std::filesystem::path state = bus.dir() / exe;
      std::filesystem::create_directories(state);
      services[exe] = &bus.start(exe, {"--instance", "bad", "--config", config.string(), "--heartbeat", "0.1",
                                       "--state-dir", state.string(), "--log-level", "warn"});
    }
    ASSERT_EQ(active_services(status, "bad", 3, 20s, bus.participant()).size(), 3u)
        << "not every service became active";
  }

  // Runs phm-inject to the end; returns its report.
  nlohmann::json inject(const std::vector<std::string>& args, const std::string& name) {
    const std::filesystem::path report = bus.dir() / (name + ".json");
    std::vector<std::string> a{"--settle", "--json", report.string(), "--log-level", "warn"};
    a.insert(a.end(), args.begin(), args.end());
    ChildProcess& p = bus.start("phm-inject", a);
    const std::optional<int> rc = p.wait(150s);
    EXPECT_EQ(rc, std::optional<int>(0)) << "phm-inject failed or did not finish:\n" << p.log();
    std::ifstream in(report);
    if (!in) {
      ADD_FAILURE() << "no report from phm-inject";
      return nlohmann::json::object();
    }
    return nlohmann::json::parse(in);
  }

  // The per-class accounting of one report.
  void check(const nlohmann::json& report) {
    ASSERT_TRUE(report.contains("classes"));
    for (const nlohmann::json& c : report.at("classes")) {
      const std::string name = c.at("class");
      SCOPED_TRACE("class " + name + ": " + c.dump());
      ASSERT_TRUE(c.at("settled").get<bool>());
      auto sent = [&](const char* topic, const char* what) -> uint64_t {
        return c.at("sent").contains(topic) ? c.at("sent").at(topic).at(what).get<uint64_t>() : 0;
      };
      auto reached = [&](const char* topic) {
        return sent(topic, "bad") + sent(topic, "good") - sent(topic, "transport_dropped");
      };
      auto obs = [&](const char* svc, const char* what) { return c.at("observed").at(svc).at(what).get<uint64_t>(); };
      // A write the transport held back past max_blocking_time was not sent (and not counted as
      // sent); in the flood that is the transport pushing back on the injector, elsewhere a failure.
      if (name != "flood") {
        for (const char* topic : {"phm_phase_currents", "phm_feature", "phm_anomaly"}) {
          EXPECT_EQ(sent(topic, "write_timeouts"), 0u) << topic;
        }
      }
      // Nothing lost, nothing counted twice: each service received what reached its readers.
      EXPECT_EQ(obs("phm-feature", "received"), reached("phm_phase_currents"));
      EXPECT_EQ(obs("phm-anomaly", "received"), reached("phm_feature") + obs("phm-feature", "published"));
      EXPECT_EQ(obs("phm-prognostics", "received"), reached("phm_feature") + obs("phm-feature", "published") +
                                                        reached("phm_anomaly") + obs("phm-anomaly", "published"));
      const Expect& e = kExpected.at(name);
      EXPECT_EQ(obs("phm-feature", "rejected"), e.feature_rejected);
      EXPECT_EQ(obs("phm-anomaly", "rejected"), e.anomaly_rejected);
      EXPECT_EQ(obs("phm-prognostics", "rejected"), e.prognostics_rejected);
      // Every window that was not rejected gives a feature; every feature that was not, a status.
      EXPECT_EQ(obs("phm-feature", "published"), obs("phm-feature", "received") - e.feature_rejected);
      EXPECT_EQ(obs("phm-anomaly", "published"), obs("phm-anomaly", "received") - e.anomaly_rejected);
      for (const char* svc : {"phm-feature", "phm-anomaly", "phm-prognostics"}) {
        EXPECT_EQ(c.at("observed").at(svc).at("state").get<int>(), static_cast<int>(phm_ACTIVE)) << svc;
      }
      if (name == "long_strings") {
        EXPECT_EQ(sent("phm_phase_currents", "bad"), 2u);
        EXPECT_EQ(reached("phm_phase_currents") + reached("phm_feature") + reached("phm_anomaly"), 0u);
      }
      if (name == "unknown_actuators") {
        for (const char* svc : {"phm-feature", "phm-anomaly", "phm-prognostics"}) {
          EXPECT_EQ(
              c.at("observed").at(svc).at("last_rejection").get<std::string>().rfind("actuator_id_not_printable", 0),
              0u)
              << svc;
        }
      }
      if (name == "good_after") {
        EXPECT_EQ(obs("phm-feature", "published"), 1u);
        EXPECT_EQ(obs("phm-anomaly", "published"), 3u);
        // The detection starts the prognosis (an estimate at its test), the next feature gives another.
        EXPECT_EQ(obs("phm-prognostics", "published"), 2u);
      }
    }
  }

  TestBus bus;
  dds::Subscription<phm_ServiceStatus> status{bus.participant()};
  std::map<std::string, ChildProcess*> services;
};

TEST_F(BadInput, EveryClassIsCountedAndTheServicesStayUpWithBoundedMemory) {
  const nlohmann::json malformed =
      inject({"--classes",
              "nan_inf,empty_sequences,mismatched_sequences,oversized_sequences,long_strings,unknown_actuators,"
              "repeated_test_ids,out_of_order_test_ids,time_backwards"},
             "malformed");
  check(malformed);

  std::map<std::string, Mem> before;
  for (const auto& [name, p] : services) {
    ASSERT_TRUE(p->running()) << name << " died";
    before[name] = memory_of(p->pid());
  }
  // The flood: acquisition windows (5000 samples a channel, 180 kB), features and statuses, each topic
  // from its own thread at full rate for 10 s.
  const nlohmann::json flood = inject({"--classes", "flood,good_after", "--flood-s", "10", "--flood-topics",
                                       "phm_phase_currents,phm_feature,phm_anomaly", "--first-test-id", "100"},
                                      "flood");
  check(flood);
  ASSERT_EQ(flood.at("classes").size(), 2u);
  const auto& fsent = flood.at("classes").at(0).at("sent");
  EXPECT_GT(fsent.at("phm_phase_currents").at("good").get<uint64_t>(), 100u) << "the flood did not flood";
  EXPECT_GT(fsent.at("phm_feature").at("good").get<uint64_t>(), 1000u) << "the flood did not flood";
  EXPECT_GT(fsent.at("phm_anomaly").at("good").get<uint64_t>(), 1000u) << "the flood did not flood";
  // The bound does not grow with what the flood sent: every reader is bounded (phm-feature's windows
  // 64 x 180 kB; phm-anomaly's features and phm-prognostics' features and statuses 1024 each, < 1 kB a
  // sample with Cyclone's overhead), so a service's peak can exceed its peak before the flood by its
  // full readers, its writers' history of unacknowledged samples (16 MiB, --max-unacked-kib) and 64 MB
  // of allocator and transport slack. An unbounded reader breaks it: phm-prognostics then held the
  // backlog, 238 MB after such a flood (docs/reliability.md).
  constexpr uint64_t kWriterKb = 16 * 1024, kSlackKb = 64 * 1024;
  const std::map<std::string, uint64_t> readers_kb{{"phm-feature", 64 * 180},
                                                   {"phm-anomaly", 1024},
                                                   {"phm-prognostics", 2 * 1024}};
  const auto& fobs = flood.at("classes").at(0).at("observed");
  for (const auto& [name, p] : services) {
    ASSERT_TRUE(p->running()) << name << " died in the flood";
    const Mem after = memory_of(p->pid());
    const uint64_t received = fobs.at(name).at("received").get<uint64_t>();
    const uint64_t bound = before[name].hwm_kb + readers_kb.at(name) + kWriterKb + kSlackKb;
    std::cout << name << ": VmHWM " << before[name].hwm_kb << " kB before the flood, " << after.hwm_kb
              << " kB after (bound " << bound << " kB, " << received << " samples received); VmRSS " << after.rss_kb
              << " kB\n";
    EXPECT_LE(after.hwm_kb, bound) << name;
  }
}

}  // namespace
}  // namespace phm::testing
