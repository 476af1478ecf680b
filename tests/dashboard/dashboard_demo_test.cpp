// dashboard_demo_test.cpp: `./phm demo --surfaces 3 --hold` (tools/demo.sh, domain 162) prints the
// dashboard's URL; after the run has ended the page is still served, with the three surfaces' six
// actuators and their surfaces from the bus; SIGTERM then ends the demo and every process it started.
#include "dashboard_process.hpp"

#include <regex>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

TEST(DashboardDemo, ThreeSurfacesOnThePageWhichStaysAfterTheRunUntilTheDemoIsStopped) {
  TestBus bus;  // for its domain and scratch folder; the demo starts its own processes
  ChildProcess demo("demo",
                    {"/bin/bash", std::string(PHM_SOURCE_DIR) + "/tools/demo.sh", bin_dir().string(), "--surfaces", "3",
                     "--hours", "2", "--no-watch", "--hold", "--dashboard-port", "0", "--domain",
                     std::to_string(bus.domain()), "--state-dir", (bus.dir() / "state").string()},
                    bus.dir());
  int port = 0;
  std::filesystem::path run;
  bool ended = false;
  for (auto deadline = std::chrono::steady_clock::now() + 120s;
       !ended && std::chrono::steady_clock::now() < deadline;) {
    const std::string log = demo.log();
    std::smatch m;
    if (run.empty() && std::regex_search(log, m, std::regex("logs and state in (\\S+)"))) run = m[1].str();
    if (port == 0 && std::regex_search(log, m, std::regex("fleet dashboard on http://127\\.0\\.0\\.1:([0-9]+)/"))) {
      port = std::stoi(m[1].str());
    }
    ended = log.find("the life has ended; the fleet dashboard stays on") != std::string::npos;
    ASSERT_TRUE(demo.running()) << log;
    if (!ended) std::this_thread::sleep_for(200ms);
  }
  ASSERT_TRUE(ended) << demo.log();
  ASSERT_GT(port, 0) << demo.log();
  // The run is over (the first surface's sequencer exited); the page is still there, with the fleet.
  const auto fleet = poll_json(
      port, "/api/fleet",
      [](const nlohmann::json& j) {
        int with_surface = 0;
        for (const auto& a : j.at("actuators")) with_surface += a.at("surface_id").is_string();
        return with_surface == 6;
      },
      20s);
  std::map<std::string, std::string> surfaces;
  for (const auto& a : fleet.at("actuators")) {
    if (a.at("surface_id").is_string()) surfaces[a.at("actuator_id")] = a.at("surface_id");
  }
  EXPECT_EQ(surfaces, (std::map<std::string, std::string>{{"ema_l1", "aileron_l"},
                                                          {"ema_l2", "aileron_l"},
                                                          {"ema_s2a", "aileron_r"},
                                                          {"ema_s2b", "aileron_r"},
                                                          {"ema_s3a", "elevator_l"},
                                                          {"ema_s3b", "elevator_l"}}))
      << fleet.dump();
  EXPECT_EQ(http::get(port, "/").status, 200);
  EXPECT_EQ(demo.stop(SIGTERM, 15000ms), std::optional<int>(0));
  // Its trap stopped what it started: the port is closed.
  EXPECT_THROW(http::get(port, "/api/fleet", 1000ms), std::runtime_error);
  if (!run.empty()) std::filesystem::remove_all(run);
}

}  // namespace
}  // namespace phm::testing
