// sequencer_retry_test.cpp: a simulator killed mid-test (issue 4, "Tests" and failure modes).
//
// A phm-ema-sim pair and phm-sequencer fly missions. One simulator is SIGKILLed while a test runs:
// its partner reports the test aborted with a reason naming it, the sequencer records the abort and
// goes on, the killed simulator is started again (as systemd's Restart= would, with the same state
// directory), a later check completes with both windows, the test ids keep increasing by one and
// the sequencer ends its run on time. Every child is stopped or killed by the harness even when an
// assertion fails.
#include "harness.hpp"

#include "phm/common/idl_util.hpp"

#include <fstream>
#include <map>
#include <set>
#include <thread>

namespace phm::testing {
namespace {

std::vector<std::string> sim_args(const std::string& id, const std::filesystem::path& scenario,
                                  const std::filesystem::path& state) {
  return {
      "--actuator",        id,  "--surface",   "srf", "--scenario", scenario.string(), "--state-dir", state.string(),
      "--partner-timeout", "1", "--log-level", "info"};
}

TEST(SequencerRetry, SimulatorKilledMidTestIsRetriedAtTheNextCheck) {
  TestBus bus;
  const auto scenario = bus.dir() / "pair.scn";
  std::ofstream(scenario) << "seed = 9\nsurface = srf\n[actuator ema_a]\nfault_phase = a\ndegradation_speed = 1\n"
                          << "[actuator ema_b]\nfault_phase = none\n";
  const auto state = bus.dir() / "state";
  std::filesystem::create_directories(state);
  dds::Subscription<phm_TestCommand> commands(bus.participant());
  dds::Subscription<phm_SimTruth> truth(bus.participant());
  dds::Subscription<phm_PhaseCurrentWindow> windows(bus.participant());
  dds::Subscription<phm_ForceSample> force(bus.participant());
  bus.start("phm-ema-sim", sim_args("ema_a", scenario, state));
  bus.start("phm-ema-sim", sim_args("ema_b", scenario, state));
  ChildProcess& seq = bus.start("phm-sequencer", {"--surface", "srf", "--actuators", "ema_a", "ema_b", "--hours", "9",
                                                  "--seed", "9", "--test-timeout", "5", "--sim-wait", "20",
                                                  "--state-dir", state.string(), "--log-level", "info"});
  const auto t0 = std::chrono::steady_clock::now();

  // Let three tests complete, then kill ema_b once it has started to exchange forces in test 4.
  const uint64_t killed_test = 4;
  const auto steps = collect<phm_ForceSample>(
      force, std::chrono::seconds(60),
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& f : got) {
          if (f.at("test_id") == killed_test && f.at("actuator_id") == "ema_b" && f.at("step").get<uint64_t>() >= 20)
            return true;
        }
        return false;
      },
      bus.participant());
  ASSERT_FALSE(steps.empty()) << "test " << killed_test << " never started";
  ASSERT_EQ(bus.children()[1].stop(SIGKILL), std::optional<int>(128 + SIGKILL));

  // The survivor reports the abort with the partner's name, within its partner time-out.
  std::vector<nlohmann::json> truths = collect<phm_SimTruth>(
      truth, std::chrono::seconds(10),
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& t : got)
          if (t.at("test_id") == killed_test && t.at("actuator_id") == "ema_a") return true;
        return false;
      },
      bus.participant());
  const auto abort = std::find_if(truths.begin(), truths.end(), [&](const nlohmann::json& t) {
    return t.at("test_id") == killed_test && t.at("actuator_id") == "ema_a";
  });
  ASSERT_NE(abort, truths.end()) << "no report of the interrupted test from the survivor";
  EXPECT_EQ(abort->at("aborted"), true);
  const std::string reason = abort->at("abort_reason").get<std::string>();
  EXPECT_NE(reason.find("ema_b"), std::string::npos) << reason;
  EXPECT_NE(reason.find("silent"), std::string::npos) << reason;
  std::cout << "test " << killed_test << " aborted: " << reason << "\n";

  // Restart the killed simulator, as systemd would after a short delay.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  bus.start("phm-ema-sim", sim_args("ema_b", scenario, state));

  // The sequencer completes its run (9 flight hours) without hanging.
  const auto rc = seq.wait(std::chrono::seconds(120));
  ASSERT_EQ(rc, std::optional<int>(0)) << "the sequencer did not end its run";
  std::cout << "run with the kill and the restart: "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  const auto more = collect<phm_SimTruth>(
      truth, std::chrono::seconds(2), [](const auto&) { return false; }, bus.participant());
  truths.insert(truths.end(), more.begin(), more.end());
  const auto cmds = collect<phm_TestCommand>(
      commands, std::chrono::milliseconds(500), [](const auto&) { return false; }, bus.participant());
  const auto wins = collect<phm_PhaseCurrentWindow>(
      windows, std::chrono::seconds(2), [](const auto&) { return false; }, bus.participant());

  // Test ids increase by one over the whole run, across the abort.
  ASSERT_GE(cmds.size(), 12u);
  uint64_t expected = 1;
  for (const auto& c : cmds) EXPECT_EQ(c.at("test_id"), expected++) << "test ids increase by one";

  // Per test: who reported, who aborted; windows per test.
  std::map<uint64_t, std::set<std::string>> ok, aborted;
  for (const auto& t : truths) {
    (t.at("aborted") == true ? aborted : ok)[t.at("test_id").get<uint64_t>()].insert(
        t.at("actuator_id").get<std::string>());
  }
  std::map<uint64_t, int> windows_per_test;
  for (const auto& w : wins) ++windows_per_test[w.at("test_id").get<uint64_t>()];
  EXPECT_EQ(windows_per_test.count(killed_test), 0u) << "an aborted test publishes no window";
  // The next check (tests 5 and 6: a check is tests 2n+1 and 2n+2) completes: both tests with both
  // truths and both windows. The sequencer waited for the restarted simulator before commanding it.
  const uint64_t next_check = killed_test % 2 == 0 ? killed_test + 1 : killed_test + 2;
  for (uint64_t id : {next_check, next_check + 1}) {
    EXPECT_EQ(ok[id].size(), 2u) << "test " << id << " of the next check did not complete";
    EXPECT_EQ(windows_per_test[id], 2) << "test " << id;
    EXPECT_TRUE(aborted[id].empty()) << "test " << id << " aborted";
  }
  // The tests before the kill completed normally.
  for (uint64_t id = 1; id < killed_test; ++id) EXPECT_EQ(ok[id].size(), 2u) << "test " << id;
  // Every commanded test ended one way or the other: reported by both, or aborted by one.
  for (const auto& c : cmds) {
    const uint64_t id = c.at("test_id");
    EXPECT_TRUE(ok[id].size() == 2 || !aborted[id].empty() || id > killed_test)
        << "test " << id << " neither completed nor aborted";
  }
  // The simulators stop cleanly.
  EXPECT_EQ(bus.children()[0].stop(SIGTERM), std::optional<int>(0));
  EXPECT_EQ(bus.children()[3].stop(SIGTERM), std::optional<int>(0));
  if (std::getenv("PHM_TEST_VERBOSE")) std::cout << seq.log();
  dump_logs_on_failure(bus);
}

}  // namespace
}  // namespace phm::testing
