// demo_secure_test.cpp: `./phm demo --secure` (tools/demo.sh --secure) runs the whole fleet with
// DDS Security: while it runs, phm-watch with the run's own `watch` identity sees both actuators'
// feature series and every service ACTIVE on the bus, and phm-watch without credentials sees
// nothing at all; phm-dashboard with the run's read-only `fleetdash` identity serves both actuators
// on /api/fleet; the demo ends with exit 0. Observed as phm-watch --once --json output (the fleet
// as read from DDS) and the dashboard's API, never from the demo's logs (but for its URL).
#include "ops_support.hpp"

#include "http_client.hpp"  // tests/dashboard/

#include <regex>
#include <set>

namespace phm::testing::ops {
namespace {

using namespace std::chrono_literals;

std::optional<nlohmann::json> last_json(const std::string& text) {
  std::optional<nlohmann::json> last;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() != '{') continue;
    try {
      last = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error&) {
    }
  }
  return last;
}

class DemoSecure : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) {
      for (const ChildProcess& c : procs_) std::cerr << "----- " << c.name() << " -----\n" << c.log() << '\n';
    }
    // SIGTERM first: the demo's trap stops the services it started.
    for (ChildProcess& c : procs_) c.stop(SIGTERM, 10s);
  }
  // Starts phm-watch --once --json on the demo's domain with `dds_config`.
  ChildProcess& start_watch(const std::string& dds_config, const std::filesystem::path& dir) {
    procs_.emplace_back("phm-watch",
                        std::vector<std::string>{(bin_dir() / "phm-watch").string(), "--domain",
                                                 std::to_string(test_domain()), "--dds-config", dds_config,
                                                 "--log-level", "warn", "--once", "--json", "--wait", "2"},
                        dir);
    return procs_.back();
  }
  static std::optional<nlohmann::json> result(ChildProcess& w) {
    if (w.wait(15s) != std::optional<int>(0)) return std::nullopt;
    return last_json(w.log());
  }
  std::deque<ChildProcess> procs_;
};

TEST_F(DemoSecure, WholeFleetRunsSecuredAndIsInvisibleWithoutCredentials) {
  ScratchDir dir("demo");
  const auto t0 = std::chrono::steady_clock::now();
  procs_.emplace_back("demo",
                      std::vector<std::string>{
                          "/bin/bash", (std::filesystem::path(PHM_SOURCE_DIR) / "tools/demo.sh").string(),
                          bin_dir().string(), "--secure", "--no-watch", "--dashboard-port", "0", "--hours",
                          PHM_DEMO_HOURS, "--rate", "0.2",  // at least 15 s: time to look at it
                          "--domain", std::to_string(test_domain()), "--state-dir", (dir.path() / "state").string()},
                      dir.path());
  ChildProcess& demo = procs_.back();

  // The run folder, from the demo's first line.
  std::filesystem::path run;
  const std::regex run_line("phm demo: logs and state in (\\S+)");
  for (auto deadline = std::chrono::steady_clock::now() + 60s;
       run.empty() && std::chrono::steady_clock::now() < deadline;) {
    std::smatch m;
    const std::string log = demo.log();
    if (std::regex_search(log, m, run_line))
      run = m[1].str();
    else
      std::this_thread::sleep_for(100ms);
    ASSERT_TRUE(demo.running() || !run.empty()) << "the demo ended before it started its fleet";
  }
  ASSERT_FALSE(run.empty()) << "no 'logs and state in' line";
  const std::string watch_config = file_uri(run / "security" / "watch" / "cyclone.xml");
  ASSERT_TRUE(std::filesystem::exists(run / "security" / "watch" / "cyclone.xml"));

  // The dashboard's URL, printed before the sequencer starts.
  int port = 0;
  for (auto deadline = std::chrono::steady_clock::now() + 30s;
       port == 0 && std::chrono::steady_clock::now() < deadline;) {
    std::smatch url;
    const std::string log = demo.log();
    if (std::regex_search(log, url, std::regex("fleet dashboard on http://127\\.0\\.0\\.1:([0-9]+)/"))) {
      port = std::stoi(url[1].str());
    } else {
      std::this_thread::sleep_for(100ms);
    }
  }
  ASSERT_GT(port, 0) << "no 'fleet dashboard on' line";
  nlohmann::json fleet;
  bool dashboard_both = false;

  // Secured view: both actuators with features, the six services ACTIVE. Each round, a watcher
  // without credentials listens on the same bus at the same time.
  const std::set<std::string> services = {"phm-feature", "phm-anomaly", "phm-prognostics", "phm-ema-sim",
                                          "phm-sequencer"};
  nlohmann::json seen, blind;
  pid_t blind_pid = 0;
  bool complete = false;
  for (auto deadline = std::chrono::steady_clock::now() + 60s;
       !complete && std::chrono::steady_clock::now() < deadline && demo.running();) {
    ChildProcess& secured_watch = start_watch(watch_config, dir.path());
    ChildProcess& blind_watch = start_watch(dds_config_uri(), dir.path());
    blind_pid = blind_watch.pid();
    auto j = result(secured_watch);
    auto b = result(blind_watch);
    if (!j || !b) continue;
    seen = *j;
    blind = *b;
    std::set<std::string> actuators, active;
    int sims = 0;
    for (const auto& a : seen.at("actuators")) {
      if (a.at("f1").is_number()) actuators.insert(a.at("actuator_id").get<std::string>());
    }
    for (const auto& s : seen.at("services")) {
      if (s.at("state") == "active" && services.count(s.at("service").get<std::string>())) {
        active.insert(s.at("service").get<std::string>());
        sims += s.at("service") == "phm-ema-sim";
      }
    }
    complete = actuators.count("ema_l1") && actuators.count("ema_l2") && active == services && sims == 2;
    // The dashboard, secured with its read-only identity, shows both actuators' features.
    if (auto r = http::raw(port, http::request("GET", "/api/fleet")); r && r->status == 200) {
      fleet = nlohmann::json::parse(r->body);
      int with_feature = 0;
      for (const auto& a : fleet.at("actuators")) with_feature += a.at("feature_value").is_number();
      dashboard_both = dashboard_both || with_feature == 2;
    }
    complete = complete && dashboard_both;
  }
  ASSERT_TRUE(complete) << "the secured watch (or dashboard) never saw the whole fleet; last view: " << seen.dump()
                        << "\nthe dashboard's: " << fleet.dump();

  // Without credentials, at the same time: the bus is empty (but for the watcher's own heartbeat).
  EXPECT_TRUE(blind.at("actuators").empty()) << blind.dump();
  for (const auto& s : blind.at("services")) {
    EXPECT_EQ(s.at("pid").get<pid_t>(), blind_pid) << "seen without credentials: " << s.dump();
  }

  EXPECT_EQ(demo.wait(90s), std::optional<int>(0)) << "the secured demo did not complete";
  std::cout << "secured demo (" << PHM_DEMO_HOURS << " flight hours) took "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  std::filesystem::remove_all(run);
}

}  // namespace
}  // namespace phm::testing::ops
