// two_hosts_test.cpp: issue 9, "Two hosts". Two network namespaces joined by a veth pair stand for two
// hosts: the simulated world (two phm-ema-sim and phm-sequencer) in one, the services (phm-feature,
// phm-anomaly, phm-prognostics) and this test's observer in the other. Each side has a Cyclone config
// bound to its end of the veth, unicast discovery with both addresses as peers. The addresses
// (10.231.0.1/24, 10.231.0.2/24) exist only inside the namespaces. Mid-run the link is taken down for a
// few seconds and brought back. Checked: every window the simulators produced (every commanded test
// that was not aborted, from a phm-probe on the simulators' side) gives exactly one feature and exactly
// one anomaly status on the services' side, and nothing else appears. Needs root (ip netns); skipped
// otherwise. The namespaces are deleted at the end, also when the test fails.
#include "../integration/harness.hpp"

#include "phm/common/idl_util.hpp"

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <sstream>
#include <thread>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

std::string ip_tool() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return {};
}

// The two namespaces and the veth pair; the destructor deletes them whatever happened.
struct Namespaces {
  std::string ip, a, b;
  bool ok = false;
  Namespaces(std::string ip_path, const std::string& tag)
      : ip(std::move(ip_path)), a("phm9a-" + tag), b("phm9b-" + tag) {
    const std::string cmds[] = {
        ip + " netns add " + a,
        ip + " netns add " + b,
        ip + " link add veth-" + tag + "a netns " + a + " type veth peer name veth-" + tag + "b netns " + b,
        ip + " -n " + a + " addr add 10.231.0.1/24 dev veth-" + tag + "a",
        ip + " -n " + b + " addr add 10.231.0.2/24 dev veth-" + tag + "b",
        ip + " -n " + a + " link set lo up",
        ip + " -n " + b + " link set lo up",
        ip + " -n " + a + " link set veth-" + tag + "a up",
        ip + " -n " + b + " link set veth-" + tag + "b up",
    };
    for (const std::string& c : cmds) {
      if (sh(c) != 0) {
        ADD_FAILURE() << "failed: " << c;
        return;
      }
    }
    ok = true;
  }
  ~Namespaces() {
    (void)sh(ip + " netns del " + a + " 2>/dev/null");
    (void)sh(ip + " netns del " + b + " 2>/dev/null");
  }
};

std::string cyclone_config(const std::string& interface) {
  // Loopback-style settings (deploy/dds/cyclone-loopback.xml) on the veth instead of lo. The lease
  // (10 s) outlasts the outage, so no participant is declared dead: the writers keep what the other
  // side has not acknowledged (reliable, KEEP_ALL) and retransmit it when the link is back. WhcHigh
  // sizes that store: 64 MB hold about 350 windows (180 kB), minutes of this run's traffic.
  return "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"" + interface +
         "\"/></Interfaces><AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"10.231.0.1\"/><Peer address=\"10.231.0.2\"/></Peers><LeaseDuration>10s</LeaseDuration>"
         "</Discovery><Internal><Watermarks><WhcHigh>64MB</WhcHigh></Watermarks></Internal>"
         "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing></Domain></CycloneDDS>";
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '{') continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
    }
  }
  return out;
}

TEST(TwoHosts, NoWindowIsLostWhenTheLinkGoesDownAndComesBack) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces (ip netns add); not root, skipped";
  const std::string ip = ip_tool();
  if (ip.empty()) GTEST_SKIP() << "the ip tool (iproute2) is not installed; skipped";
  const std::string tag = std::to_string(getpid() % 100000);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("phm-two-hosts-" + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Namespaces ns(ip, tag);
  ASSERT_TRUE(ns.ok);
  const std::filesystem::path conf_a = dir / "cyclone-a.xml", conf_b = dir / "cyclone-b.xml";
  std::ofstream(conf_a) << cyclone_config("veth-" + tag + "a");
  std::ofstream(conf_b) << cyclone_config("veth-" + tag + "b");
  const std::string domain = std::to_string(test_domain());

  std::deque<ChildProcess> procs;
  auto start = [&](const std::string& netns, const std::filesystem::path& conf, const std::string& exe,
                   std::vector<std::string> args) -> ChildProcess& {
    std::vector<std::string> argv{ip,
                                  "netns",
                                  "exec",
                                  netns,
                                  (bin_dir() / exe).string(),
                                  "--domain",
                                  domain,
                                  "--dds-config",
                                  "file://" + conf.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    procs.emplace_back(exe, std::move(argv), dir);
    return procs.back();
  };
  // On failure, whatever the exit path, the logs of every process (before they are killed).
  struct DumpOnFailure {
    std::deque<ChildProcess>& procs;
    ~DumpOnFailure() {
      if (!::testing::Test::HasFailure()) return;
      for (const ChildProcess& c : procs) std::cerr << "----- " << c.name() << " -----\n" << c.log() << '\n';
    }
  } dump{procs};

  // This process observes from the services' side: its DDS threads are created after setns.
  const int self_ns = open("/proc/self/ns/net", O_RDONLY);
  ASSERT_GE(self_ns, 0);
  const int ns_b = open(("/var/run/netns/" + ns.b).c_str(), O_RDONLY);
  ASSERT_GE(ns_b, 0);
  ASSERT_EQ(setns(ns_b, CLONE_NEWNET), 0);
  close(ns_b);
  {
    dds::Participant observer(static_cast<dds_domainid_t>(test_domain()), "file://" + conf_b.string());
    dds::Subscription<phm_FeatureSample> features(observer);
    dds::Subscription<phm_AnomalyStatus> anomaly(observer);

    const auto state_b = dir / "state-b", state_a = dir / "state-a";
    std::filesystem::create_directories(state_b);
    std::filesystem::create_directories(state_a);
    for (const char* exe : {"phm-feature", "phm-anomaly", "phm-prognostics"}) {
      start(ns.b, conf_b, exe, {"--state-dir", state_b.string(), "--log-level", "warn"});
    }
    // Ground truth on the simulators' side: every command and every test's outcome.
    ChildProcess& cmd_probe = start(ns.a, conf_a, "phm-probe",
                                    {"--log-level", "warn", "expect", "--topic", "phm_test_command", "--count",
                                     "100000", "--timeout", "80"});
    ChildProcess& truth_probe = start(ns.a, conf_a, "phm-probe",
                                      {"--log-level", "warn", "expect", "--topic", "phm_sim_truth", "--count", "100000",
                                       "--timeout", "80"});
    const auto scenario = dir / "pair.scn";
    std::ofstream(scenario) << "seed = 9\nsurface = srf\n[actuator ema_a]\nfault_phase = a\ndegradation_speed = 1\n"
                            << "[actuator ema_b]\nfault_phase = none\n";
    for (const char* id : {"ema_a", "ema_b"}) {
      start(ns.a, conf_a, "phm-ema-sim",
            {"--actuator", id, "--surface", "srf", "--scenario", scenario.string(), "--state-dir", state_a.string(),
             "--partner-timeout", "2", "--log-level", "warn"});
    }
    std::this_thread::sleep_for(2s);  // the probes' readers match before the first command
    ChildProcess& seq = start(ns.a, conf_a, "phm-sequencer",
                              {"--surface", "srf", "--actuators", "ema_a", "ema_b", "--hours", "20", "--seed", "9",
                               "--test-timeout", "8", "--sim-wait", "30", "--state-dir", state_a.string(),
                               "--log-level", "info"});

    std::map<std::pair<std::string, uint64_t>, int> feature_count, anomaly_count;
    auto take = [&] {
      features.reader().take_each([&](const phm_FeatureSample& s, const dds_sample_info_t&) {
        ++feature_count[{idl::get_string(s.actuator_id), s.test_id}];
      });
      anomaly.reader().take_each([&](const phm_AnomalyStatus& s, const dds_sample_info_t&) {
        ++anomaly_count[{idl::get_string(s.actuator_id), s.test_id}];
      });
    };
    // Run until a few windows have come through, then the outage.
    const auto t0 = std::chrono::steady_clock::now();
    while (feature_count.size() < 4 && std::chrono::steady_clock::now() - t0 < 60s) {
      take();
      std::this_thread::sleep_for(50ms);
    }
    ASSERT_GE(feature_count.size(), 4u) << "the chain did not start";
    const std::size_t before_outage = feature_count.size();
    ASSERT_EQ(sh(ip + " -n " + ns.a + " link set veth-" + tag + "a down"), 0);
    std::this_thread::sleep_for(4s);
    take();
    const std::size_t during_outage = feature_count.size();
    ASSERT_EQ(sh(ip + " -n " + ns.a + " link set veth-" + tag + "a up"), 0);
    std::cout << "features before the outage " << before_outage << ", at its end " << during_outage << '\n';

    // The sequencer stops at its hour limit; then everything still in flight arrives.
    const std::optional<int> rc = seq.wait(70s);
    EXPECT_EQ(rc, std::optional<int>(0)) << "the sequencer did not finish its run";
    std::this_thread::sleep_for(1s);
    cmd_probe.stop(SIGTERM);
    truth_probe.stop(SIGTERM);

    std::set<uint64_t> aborted;
    for (const auto& t : json_lines(truth_probe.log())) {
      if (t.value("aborted", false)) aborted.insert(t.at("test_id").get<uint64_t>());
    }
    std::set<std::pair<std::string, uint64_t>> windows;
    for (const auto& c : json_lines(cmd_probe.log())) {
      const uint64_t id = c.at("test_id").get<uint64_t>();
      if (!aborted.count(id)) windows.insert({c.at("monitored_actuator").get<std::string>(), id});
    }
    ASSERT_GE(windows.size(), 8u) << "too few tests to say anything";
    // Whatever is still on its way after the run (retransmissions) arrives within a few seconds.
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    auto complete = [&] {
      for (const auto& w : windows) {
        if (!feature_count.count(w) || !anomaly_count.count(w)) return false;
      }
      return true;
    };
    while (!complete() && std::chrono::steady_clock::now() < deadline) {
      take();
      std::this_thread::sleep_for(50ms);
    }
    std::this_thread::sleep_for(1s);
    take();
    std::cout << windows.size() << " windows produced (" << aborted.size() << " tests aborted), "
              << feature_count.size() << " features, " << anomaly_count.size() << " anomaly statuses\n";
    for (const auto& w : windows) {
      EXPECT_EQ(feature_count[w], 1) << "feature of " << w.first << " test " << w.second;
      EXPECT_EQ(anomaly_count[w], 1) << "anomaly status of " << w.first << " test " << w.second;
    }
    for (const auto& [k, n] : feature_count)
      EXPECT_TRUE(windows.count(k)) << "a feature without a window: " << k.first << " " << k.second;
    for (const auto& [k, n] : anomaly_count)
      EXPECT_TRUE(windows.count(k)) << "a status without a window: " << k.first << " " << k.second;
    for (ChildProcess& c : procs) c.stop(SIGTERM);
  }
  ASSERT_EQ(setns(self_ns, CLONE_NEWNET), 0);
  close(self_ns);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace phm::testing
