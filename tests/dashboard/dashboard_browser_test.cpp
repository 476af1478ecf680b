// dashboard_browser_test.cpp: a real browser on phm-dashboard's pages during a short run on the bus
// (domain 161). The test publishes two actuators' samples on loopback DDS; browser_check.py (headless
// chromium through chromedriver) asserts on the DOM after the scripts ran: the rows, the RUL value
// published on phm_rul, and a new value that the test publishes while the page is open arriving
// without a reload; then the actuator page's charts. Screenshots: build/tests/dashboard/artifacts/.
// Skipped (exit 77 from the script) only where chromium, chromedriver or python3-selenium is missing.
#include "dashboard_process.hpp"
#include "samples.hpp"

namespace phm::testing {
namespace {

namespace s = samples;
using namespace std::chrono_literals;

TEST(DashboardBrowser, TheFleetPageShowsTheBusRowsAndALiveChangeWithoutAReload) {
  TestBus bus;
  BusInputs in(bus.participant());
  const int port = start_dashboard(bus);
  ASSERT_GT(port, 0);
  ASSERT_TRUE(in.matched());
  // ema_b1: detected at 40 FH, estimates from then on; ema_b2: healthy.
  for (uint64_t t = 1; t <= 30; ++t) {
    const double fh = 2.0 * t;
    in.feature.write(s::feature("ema_b1", t, fh, 0.001 * std::exp(0.05 * t)));
    in.anomaly.write(s::anomaly("ema_b1", t, fh, std::min(1.0, 0.04 * t), fh >= 40.0, 40.0));
    if (fh >= 40.0) in.rul.write(s::rul("ema_b1", t, fh, 90.0 - t, 123.5 + 30 - t, 170.0 - t));
    in.feature.write(s::feature("ema_b2", t, fh, 0.001));
    in.anomaly.write(s::anomaly("ema_b2", t, fh, 0.01, false));
  }
  uint64_t command_id = 0;  // volatile: repeated until the dashboard's reader has matched (it_dashboard_bus)
  poll_json(port, "/api/fleet", [&](const nlohmann::json& j) {
    in.command.write(s::command("aileron_b", "ema_b1", "ema_b2", ++command_id));
    const auto* r = find_row(j, "ema_b1");
    return r && (*r)["rul_p50_h"] == 123.5 && (*r)["surface_id"] == "aileron_b" && find_row(j, "ema_b2");
  });

  const auto ready = bus.dir() / "browser.ready";
  const std::filesystem::path out = PHM_ARTIFACT_DIR;
  std::filesystem::create_directories(out);
  ChildProcess browser("browser_check",
                       {"/usr/bin/python3", PHM_BROWSER_CHECK, "--url", "http://127.0.0.1:" + std::to_string(port),
                        "--actuator", "ema_b1", "--rul50", "123.5", "--others", "ema_b2", "--surface", "aileron_b",
                        "--ready-file", ready.string(), "--live-rul50", "77.0", "--out", out.string()},
                       bus.dir());
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!std::filesystem::exists(ready) && browser.running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  if (std::filesystem::exists(ready)) in.rul.write(s::rul("ema_b1", 31, 62.0, 60.0, 77.0, 99.0));
  const auto rc = browser.wait(60s);
  std::printf("%s\n", browser.log().c_str());
  if (rc == 77) GTEST_SKIP() << browser.log();
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 0) << browser.log();
  EXPECT_TRUE(std::filesystem::exists(out / "fleet.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "actuator.png"));
}

}  // namespace
}  // namespace phm::testing
