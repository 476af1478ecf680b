// ema_sim_bus_test.cpp: two phm-ema-sim processes coupled over phm_force (issue 4).
//
// - The DDS-coupled test computes what the in-process co-simulation of plant_sim computes, and agrees
//   with the monolithic pair (currents' RMS within 0.5 %).
// - A killed partner aborts the test with a clear status; the survivor stays up and stops cleanly.
// - A pair plus the sequencer produce four tests per mission, two windows per test, increasing ids.
#include "harness.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/plant_sim/cosim.hpp"
#include "phm/plant_sim/pair_test.hpp"
#include "phm/plant_sim/test_plan.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <thread>

namespace phm::testing {
namespace {

std::filesystem::path write_scenario(const std::filesystem::path& dir, double wf) {
  const auto path = dir / "pair.scn";
  std::ofstream(path) << "seed = 5\nsurface = srf\n[actuator ema_a]\nfault_phase = a\ndegradation_speed = 0\n"
                      << "initial_fault_ratio = " << wf << "\n[actuator ema_b]\nfault_phase = none\n";
  return path;
}

void start_pair(TestBus& bus, const std::filesystem::path& scenario, const std::string& timeout = "3") {
  for (const char* id : {"ema_a", "ema_b"}) {
    bus.start("phm-ema-sim", {"--actuator", id, "--surface", "srf", "--scenario", scenario.string(),
                              "--partner-timeout", timeout, "--log-level", "warn"});
  }
}

void wait_active(TestBus& bus, const std::set<std::string>& instances) {
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  std::set<std::string> active;
  collect<phm_ServiceStatus>(
      status, std::chrono::seconds(15),
      [&](const std::vector<nlohmann::json>& v) {
        for (const nlohmann::json& j : v)
          if (j.at("state") == static_cast<int>(phm_ACTIVE)) active.insert(j.at("instance").get<std::string>());
        return std::includes(active.begin(), active.end(), instances.begin(), instances.end());
      },
      bus.participant());
  ASSERT_TRUE(std::includes(active.begin(), active.end(), instances.begin(), instances.end()));
}

void command(dds::Publisher<phm_TestCommand>& pub, uint64_t test_id, uint64_t seed, double ambient) {
  phm_TestCommand c{};
  idl::set_string(c.surface_id, "srf");
  c.test_id = test_id;
  c.kind = phm_PRE_FLIGHT;
  idl::set_string(c.monitored_actuator, "ema_a");
  idl::set_string(c.opposing_actuator, "ema_b");
  c.ambient_temp_c = ambient;
  c.seed = seed;
  pub.write(c);
}

double rms(const nlohmann::json& seq) {
  double s = 0.0;
  for (const auto& x : seq) s += x.get<double>() * x.get<double>();
  return std::sqrt(s / static_cast<double>(seq.size()));
}
double rms(const std::vector<float>& v) {
  double s = 0.0;
  for (float x : v) s += static_cast<double>(x) * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

TEST(EmaSimBus, CoupledOverDdsMatchesTheInProcessPair) {
  TestBus bus;
  const double wf = 0.3;
  start_pair(bus, write_scenario(bus.dir(), wf));
  wait_active(bus, {"ema_a", "ema_b"});
  dds::Subscription<phm_PhaseCurrentWindow> windows(bus.participant());
  dds::Publisher<phm_TestCommand> pub(bus.participant());
  command(pub, 1, 42, 10.0);
  const auto got = collect_n(windows, 2, std::chrono::seconds(60), bus.participant());
  ASSERT_EQ(got.size(), 2u);

  plant::HealthState mon;
  mon.fault_ratio[0] = wf;
  plant::TestOptions opt;
  opt.seed = 42;
  opt.ambient_temp_c = 10.0;
  opt.execution = plant::ExecutionMode::kCoSimulation;
  const plant::PairTestResult cosim = plant::run_pair_test_cosim(
      plant::make_pair_test_plan(plant::default_params(), mon, {}, opt));
  opt.execution = plant::ExecutionMode::kMonolithic;
  const plant::PairTestResult mono = plant::run_pair_test(plant::default_params(), mon, {}, opt);
  for (const auto& w : got) {
    const bool monitored = w.at("role") == static_cast<int>(phm_ROLE_MONITORED);
    EXPECT_EQ(w.at("actuator_id"), monitored ? "ema_a" : "ema_b");
    const plant::AcquisitionWindow& ref = monitored ? cosim.monitored : cosim.opposing;
    const plant::AcquisitionWindow& ref_mono = monitored ? mono.monitored : mono.opposing;
    const std::vector<const std::vector<float>*> ref_phases{&ref.i_a, &ref.i_b, &ref.i_c};
    const std::vector<const std::vector<float>*> mono_phases{&ref_mono.i_a, &ref_mono.i_b, &ref_mono.i_c};
    int p = 0;
    for (const char* phase : {"i_a", "i_b", "i_c"}) {
      const double bus_rms = rms(w.at(phase));
      const double dev_cosim = std::abs(bus_rms - rms(*ref_phases[p])) / rms(*ref_phases[p]);
      const double dev_mono = std::abs(bus_rms - rms(*mono_phases[p])) / rms(*mono_phases[p]);
      std::cout << (monitored ? "monitored " : "opposing  ") << phase << " RMS over DDS " << bus_rms
                << " A; vs in-process co-simulation " << dev_cosim * 100 << " %, vs monolithic " << dev_mono * 100
                << " %\n";
      EXPECT_LT(dev_cosim, 0.005) << phase;
      EXPECT_LT(dev_mono, 0.005) << phase;
      ++p;
    }
  }
}

TEST(EmaSimBus, KilledPartnerAbortsTheTestCleanly) {
  TestBus bus;
  start_pair(bus, write_scenario(bus.dir(), 1e-4), "1");
  wait_active(bus, {"ema_a", "ema_b"});
  ASSERT_EQ(bus.children()[1].stop(SIGKILL), std::optional<int>(128 + SIGKILL));
  dds::Subscription<phm_SimTruth> truth(bus.participant());
  dds::Publisher<phm_TestCommand> pub(bus.participant());
  const auto t0 = std::chrono::steady_clock::now();
  command(pub, 1, 3, 0.0);
  const auto got = collect_n(truth, 1, std::chrono::seconds(20), bus.participant());
  ASSERT_EQ(got.size(), 1u) << "no status from the surviving simulator";
  EXPECT_EQ(got[0].at("actuator_id"), "ema_a");
  EXPECT_EQ(got[0].at("aborted"), true);
  EXPECT_NE(got[0].at("abort_reason").get<std::string>().find("ema_b"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10)) << "the abort took too long";
  EXPECT_TRUE(bus.children()[0].running());
  // A clean exit on SIGTERM, within ChildProcess's default 3 s. It takes about 1 s here, not less: the
  // survivor's coupling writer holds data the killed partner never acknowledged, and Cyclone holds the
  // deletion of such a writer for its WriterLingerDuration (1 s by default) while the partner's lease
  // (2 s) has not expired (measured: 0.98-1.00 s; 0.11 s with the linger set to 100 ms). A 1 s limit
  // here failed once in a loaded clean-clone run.
  EXPECT_EQ(bus.children()[0].stop(SIGTERM), std::optional<int>(0));
}

// The test process plays ema_b. A partner sample that is not finite aborts ema_a's test with a
// counted reason on phm_sim_truth; a finite partner rod position the plant cannot integrate (1e300 m: the
// attachment force overflows and its solver fails in the
// force reader's listener, on Cyclone's thread) aborts the test the same way instead of ending the
// process in std::terminate. ema_a stays up and stops cleanly.
TEST(EmaSimBus, ABadPartnerSampleAbortsTheTestWithAReason) {
  TestBus bus;
  ChildProcess& sim = bus.start("phm-ema-sim", {"--actuator", "ema_a", "--surface", "srf", "--scenario",
                                                write_scenario(bus.dir(), 1e-4).string(), "--partner-timeout", "10",
                                                "--log-level", "warn"});
  wait_active(bus, {"ema_a"});
  dds::Subscription<phm_SimTruth> truth(bus.participant());
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  dds::Publisher<phm_ForceSample> force(bus.participant());
  dds::Publisher<phm_TestCommand> pub(bus.participant());
  const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (force.writer().matched_readers() < 1 && std::chrono::steady_clock::now() < match_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(force.writer().matched_readers(), 1u);
  struct Case {
    uint64_t test_id;
    double force_n;
    double position_m;
    double velocity_m_s;
    const char* reason;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Case& k :
       {Case{1, 0.0, 0.0, nan, "non_finite_partner_force"}, Case{2, 0.0, 1e300, 0.0, "plant failure"}}) {
    SCOPED_TRACE(k.reason);
    command(pub, k.test_id, 7, 10.0);
    phm_ForceSample f{};
    idl::set_string(f.actuator_id, "ema_b");
    idl::set_string(f.surface_id, "srf");
    f.test_id = k.test_id;
    f.step = 0;
    f.force_n = k.force_n;
    f.rod_position_m = k.position_m;
    f.rod_velocity_m_s = k.velocity_m_s;
    std::vector<nlohmann::json> got;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (got.empty() && std::chrono::steady_clock::now() < deadline) {
      force.write(f);  // again and again: a sample before the command's test began may be missed
      got = collect_n(truth, 1, std::chrono::milliseconds(100), bus.participant());
    }
    ASSERT_EQ(got.size(), 1u) << "no phm_sim_truth from ema_a";
    EXPECT_EQ(got[0].at("test_id"), k.test_id);
    EXPECT_EQ(got[0].at("aborted"), true);
    EXPECT_NE(got[0].at("abort_reason").get<std::string>().find(k.reason), std::string::npos)
        << got[0].at("abort_reason");
    EXPECT_TRUE(sim.running()) << "phm-ema-sim died";
  }
  // The non-finite sample is counted as a rejection in ema_a's heartbeat.
  const auto beats = collect<phm_ServiceStatus>(
      status, std::chrono::seconds(5),
      [](const auto& v) {
        for (const auto& j : v)
          if (j.at("instance") == "ema_a" && j.at("rejected").template get<uint64_t>() >= 1) return true;
        return false;
      },
      bus.participant());
  bool counted = false;
  for (const auto& j : beats) {
    counted |= j.at("instance") == "ema_a" && j.at("rejected").get<uint64_t>() == 1 &&
               j.at("last_rejection").get<std::string>().find("non_finite_partner_force") != std::string::npos;
  }
  EXPECT_TRUE(counted) << "the rejected partner sample is not in ema_a's heartbeat";
  EXPECT_EQ(sim.stop(SIGTERM), std::optional<int>(0));
}

TEST(EmaSimBus, PairAndSequencerRunFourTestsPerMission) {
  TestBus bus;
  start_pair(bus, write_scenario(bus.dir(), 0.01));
  // Transient-local, as phm-prognostics reads them: the writer's history reaches this reader even when
  // the sequencer publishes its first command before it has discovered the reader (a loaded machine).
  dds::Subscription<phm_TestCommand> commands(bus.participant(), dds::qos::command_log_reader());
  dds::Subscription<phm_PhaseCurrentWindow> windows(bus.participant());
  ChildProcess& seq = bus.start("phm-sequencer", {"--surface", "srf", "--actuators", "ema_a", "ema_b", "--hours", "3",
                                                  "--seed", "8", "--log-level", "warn"});
  ASSERT_EQ(seq.wait(std::chrono::seconds(150)), std::optional<int>(0)) << "the sequencer did not finish";
  const auto cmds = collect<phm_TestCommand>(
      commands, std::chrono::seconds(2), [](const auto&) { return false; }, bus.participant());
  ASSERT_FALSE(cmds.empty());
  const auto wins = collect_n(windows, 2 * cmds.size(), std::chrono::seconds(20), bus.participant());
  std::map<uint32_t, int> per_mission;
  uint64_t expected_id = 1;
  for (const auto& c : cmds) {
    EXPECT_EQ(c.at("test_id"), expected_id++) << "test ids increase by one";
    ++per_mission[c.at("mission").get<uint32_t>()];
  }
  // Every mission has its pre- and post-flight check, each two tests with the roles inverted.
  EXPECT_GE(per_mission.size(), 2u);
  for (const auto& [m, n] : per_mission) EXPECT_EQ(n, 4) << "mission " << m;
  EXPECT_EQ(wins.size(), 2 * cmds.size()) << "two windows (monitored, opposing) per test";
  std::map<uint64_t, std::set<std::string>> monitored;
  for (const auto& w : wins) {
    if (w.at("role") == static_cast<int>(phm_ROLE_MONITORED)) monitored[w.at("test_id")].insert(w.at("actuator_id"));
  }
  for (const auto& c : cmds) {
    EXPECT_EQ(monitored[c.at("test_id")], std::set<std::string>{c.at("monitored_actuator").get<std::string>()});
  }
}

}  // namespace
}  // namespace phm::testing
