// prognostics_bus_test.cpp: phm-anomaly → phm-prognostics on the bus (issue 6).
//
// The test process publishes a seeded feature series per actuator (flat, then growing as Eq. 24
// f(t) = A + B t² + C e^{D t}, with noise). The anomaly service declares the fault, the prognostics
// service publishes RUL percentiles after every later feature. Checked:
// - percentiles ordered, and an estimate for every feature after detection;
// - a prognostics service SIGKILLed twice mid-series (before and after the detection) and restarted on its state directory ends with the
//   same estimate, per test id, as an undisturbed run (no test id missing, none different);
// - a dashboard joining after the run gets the last estimate of every actuator;
// - the same with the exposure model: the test also plays the flight-control computer (one test command
//   per test, the segments of the mission flown since the previous one), and the killed service gets the
//   commands it missed from the sequencer writer's transient-local history.
#include "harness.hpp"

#include "phm/common/idl_util.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <random>

namespace phm::testing {
namespace {

constexpr int kSamples = 260;
const std::vector<std::string> kActuators{"ema_p1", "ema_p2"};

double feature_at(int k, int actuator, std::mt19937_64& rng) {
  const double t = 0.75 * k;                          // flight hours: two checks per 1.5 h mission
  const double onset = 0.75 * (140 + 20 * actuator);  // the fault grows after the baseline
  const double dt = std::max(0.0, t - onset);
  std::normal_distribution<double> noise(0.0, 0.05);
  return 6.0 + 2e-4 * dt * dt + 0.05 * (std::exp(0.03 * dt) - 1.0) + noise(rng);
}

std::vector<phm_FeatureSample> series() {
  std::vector<phm_FeatureSample> out;
  std::mt19937_64 rng(77);
  for (int k = 1; k <= kSamples; ++k) {
    for (std::size_t a = 0; a < kActuators.size(); ++a) {
      phm_FeatureSample s{};
      idl::set_string(s.actuator_id, kActuators[a]);
      s.test_id = static_cast<uint64_t>(k);
      s.flight_hours = 0.75 * k;
      s.f1 = feature_at(k, static_cast<int>(a), rng);
      s.f2 = s.f3 = s.fv = s.i_neg_a = s.i_pos_a = s.neg_seq_ratio = s.z_neg_ohm = 0.0;
      out.push_back(s);
    }
  }
  return out;
}

std::vector<std::string> service_args(const std::filesystem::path& state, const char* instance,
                                      const std::filesystem::path& config = {}) {
  std::vector<std::string> a{"--state-dir", state.string(), "--instance", instance,
                             "--log-level", "warn",         "--feature",  "f1"};
  if (std::string(instance) == "pp") a.insert(a.end(), {"--threshold", "9.0"});
  if (!config.empty()) a.insert(a.end(), {"--config", config.string()});
  return a;
}

// The exposure model on f1: a monotone health map of this series' f1 to a fault ratio (any map does for
// the restart check), small futures to keep the start-up short.
std::filesystem::path exposure_config(const std::filesystem::path& dir) {
  const nlohmann::json c = {
      {"feature", "f1"},
      {"model", "exposure"},
      {"threshold", 9.0},
      {"prognoser",
       {{"feature_scale", "log"},
        {"window_size", 50},
        {"particle_count", 200},
        {"health_map",
         {{"feature", {6.02, 6.2, 6.6, 7.5, 9.0, 12.0}}, {"fault_ratio", {0.02, 0.05, 0.1, 0.25, 0.6, 0.9}}}}}},
      {"exposure", {{"future_paths", 16}, {"future_missions", 256}, {"rate_noise_per_sqrt_exposure", 0.1}}}};
  const auto f = dir / "prognostics_exposure.json";
  std::ofstream(f) << c.dump(2);
  return f;
}

// The test command of test k: both actuators of the surface; the mission flown before it (none before
// the first test).
struct Command {
  phm_TestCommand c{};
  std::vector<phm_MissionSegment> segments;
};
Command command(int k) {
  Command out;
  phm_TestCommand& c = out.c;
  idl::set_string(c.surface_id, "srf_p");
  idl::set_string(c.monitored_actuator, kActuators[0]);
  idl::set_string(c.opposing_actuator, kActuators[1]);
  c.test_id = static_cast<uint64_t>(k);
  c.kind = phm_POST_FLIGHT;
  c.flight_hours = 0.75 * k;
  c.ambient_temp_c = 10.0;
  c.seed = static_cast<uint64_t>(k);
  if (k > 1) {
    const uint32_t m = static_cast<uint32_t>(k - 2);
    const double ground = -30.0 + static_cast<double>((k * 37) % 70);  // a varied, seeded weather
    out.segments = {{phm_PHASE_TAKEOFF, 0.1, ground, -54.0, 0.4, m},
                    {phm_PHASE_CRUISE, 0.5, -54.0, -54.0, 0.15, m},
                    {phm_PHASE_LANDING, 0.15, -54.0, ground, 0.35, m}};
  }
  c.mission = static_cast<uint32_t>(std::max(0, k - 2));
  return out;
}

void wait_reader(dds::Publisher<phm_FeatureSample>& pub, uint32_t n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (pub.writer().matched_readers() < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(pub.writer().matched_readers(), n);
}

using Estimates = std::map<std::pair<std::string, uint64_t>, nlohmann::json>;

Estimates run(bool kill_midway, bool exposure = false) {
  TestBus bus;
  const auto state = bus.dir() / "state";
  std::filesystem::create_directories(state);
  const std::filesystem::path config = exposure ? exposure_config(bus.dir()) : std::filesystem::path{};
  dds::Subscription<phm_RulEstimate> rul(bus.participant());
  bus.start("phm-anomaly", service_args(state, "pa"));
  ChildProcess* prog = &bus.start("phm-prognostics", service_args(state, "pp", config));
  dds::Publisher<phm_FeatureSample> pub(bus.participant());
  std::optional<dds::Publisher<phm_TestCommand>> commands;
  if (exposure) commands.emplace(bus.participant());
  wait_reader(pub, 2);
  // A reader matched on the writer's side may not yet have matched on its own side; samples written
  // in that gap can miss it (seen with Cyclone 0.10). Let discovery settle before the series starts.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  Estimates got;
  auto take = [&] {
    rul.reader().take_each([&](const phm_RulEstimate& e, const dds_sample_info_t&) {
      got[{idl::get_string(e.actuator_id), e.test_id}] = json_io::to_json(e);
    });
  };
  const std::vector<phm_FeatureSample> all = series();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (commands && i % kActuators.size() == 0) {
      Command c = command(static_cast<int>(all[i].test_id));
      c.c.segments._length = c.c.segments._maximum = static_cast<uint32_t>(c.segments.size());
      c.c.segments._buffer = c.segments.empty() ? nullptr : c.segments.data();
      commands->write(c.c);
    }
    pub.write(all[i]);
    // Kills before the detection (test 65) and after it (test 195).
    if (kill_midway && (i == all.size() / 4 || i == all.size() * 3 / 4)) {
      // Let some estimates out, then kill without warning and restart on the same state.
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      take();
      EXPECT_EQ(prog->stop(SIGKILL), std::optional<int>(128 + SIGKILL));
      // The dead reader counts as matched until its lease expires: wait for the new one to match.
      const uint32_t before = pub.writer().matched_readers_total();
      prog = &bus.start("phm-prognostics", service_args(state, "pp", config));
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(15);
      while (pub.writer().matched_readers_total() <= before && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      EXPECT_GT(pub.writer().matched_readers_total(), before) << "the restarted service never matched";
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  }
  // Wait until both actuators have an estimate for the last feature.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    take();
    if (got.count({kActuators[0], kSamples}) && got.count({kActuators[1], kSamples})) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  take();
  // A dashboard joining now ends up with the newest estimate of each actuator.
  ChildProcess& dash = bus.start("phm-probe", {"--log-level", "warn", "expect", "--topic", "phm_rul", "--latest",
                                               "--count", "2", "--timeout", "10"});
  EXPECT_EQ(dash.wait(std::chrono::seconds(12)), std::optional<int>(0)) << "a late-joining process got nothing";
  dds::Subscription<phm_RulEstimate> late(bus.participant(), dds::qos::latest_reader());
  const auto newest = newest_per_key(late, kActuators, kSamples, std::chrono::seconds(10), bus.participant());
  for (const std::string& a : kActuators) {
    EXPECT_EQ(newest.count(a) ? newest.at(a) : 0u, static_cast<uint64_t>(kSamples))
        << a << ": the late joiner did not get the last estimate";
  }
  return got;
}

TEST(PrognosticsBus, EstimatesAfterDetectionAreOrderedAndComplete) {
  const Estimates got = run(false);
  for (const std::string& a : kActuators) {
    uint64_t first = 0;
    int valid = 0;
    for (uint64_t k = 1; k <= kSamples; ++k) {
      auto it = got.find({a, k});
      if (it == got.end()) {
        EXPECT_EQ(first, 0u) << a << ": estimate missing for test " << k << " after the first at " << first;
        continue;
      }
      if (first == 0) first = k;
      const auto& e = it->second;
      if (e.at("valid").get<bool>()) {
        ++valid;
        EXPECT_LE(e.at("rul_p05_h").get<double>(), e.at("rul_p50_h").get<double>());
        EXPECT_LE(e.at("rul_p50_h").get<double>(), e.at("rul_p95_h").get<double>());
      }
    }
    EXPECT_GT(first, 100u) << a << ": no prognosis before the baseline";
    EXPECT_GT(valid, 10) << a << ": too few valid estimates";
  }
}

// Before ActuatorTrack this failed: the history at the moment the detection arrived depended on how
// far the features had run ahead of the anomaly statuses, so a restarted (or merely slower) service
// started the prognosis on other features.
TEST(PrognosticsBus, KillAndRestartGivesTheSameEstimates) {
  const Estimates undisturbed = run(false);
  const Estimates restarted = run(true);
  ASSERT_FALSE(undisturbed.empty());
  EXPECT_EQ(restarted.size(), undisturbed.size()) << "estimates missing or extra after the restart";
  for (const auto& [key, e] : undisturbed) {
    auto it = restarted.find(key);
    ASSERT_NE(it, restarted.end()) << key.first << " test " << key.second << " missing after the restart";
    EXPECT_EQ(it->second.dump(), e.dump()) << key.first << " test " << key.second;
  }
}

// The exposure model: its state (the exposure clock, the commands seen, the filter) is persisted with the
// track, and the commands it missed while dead come back from the writer's history.
TEST(PrognosticsBus, TheExposureModelKilledAndRestartedGivesTheSameEstimates) {
  const Estimates undisturbed = run(false, true);
  const Estimates restarted = run(true, true);
  ASSERT_FALSE(undisturbed.empty());
  int exposure_estimates = 0;
  for (const auto& [key, e] : undisturbed) {
    if (e.at("model") == "exposure" && e.at("exposure_h").get<double>() > 0.0) ++exposure_estimates;
  }
  EXPECT_GT(exposure_estimates, 50) << "the exposure model did not publish";
  EXPECT_EQ(restarted.size(), undisturbed.size()) << "estimates missing or extra after the restart";
  for (const auto& [key, e] : undisturbed) {
    auto it = restarted.find(key);
    ASSERT_NE(it, restarted.end()) << key.first << " test " << key.second << " missing after the restart";
    EXPECT_EQ(it->second.dump(), e.dump()) << key.first << " test " << key.second;
  }
}

}  // namespace
}  // namespace phm::testing
