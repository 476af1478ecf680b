// chain_faults_test.cpp: issue 9, "whatever process dies, no window is lost or counted twice, and the
// published RUL is the one an undisturbed run would publish".
//
// The test process plays the simulators: it publishes a seeded series of acquisition windows for two
// actuators (balanced three-phase currents whose phase-a amplitude grows after a healthy baseline, so
// that f1, Eq. 14, rises like a winding short's). phm-feature, phm-anomaly and phm-prognostics run
// with state directories, as under systemd. In the disturbed run each of the three services is
// SIGKILLed in turn, twice, at seeded random windows and after a seeded random delay, and restarted
// at once (systemd's Restart=always). Checked on the bus, by (actuator, test id):
// - every window gives exactly one feature and one anomaly status, and from the detection on one RUL
//   estimate per feature; a service restarted between publishing and recording republishes the same
//   sample (at-least-once on the wire), so repeated samples must be identical, and they are counted;
// - the features, statuses and estimates equal those of the undisturbed run, sample for sample.
// The windows are paced at 50 per second per actuator, so that a feature service down for up to
// 0.6 s misses fewer windows than the 32 its writers' transient-local history replays (topics.hpp).
#include "harness.hpp"

#include "phm/common/idl_util.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <thread>

namespace phm::testing {
namespace {

using namespace std::chrono_literals;

constexpr uint64_t kTests = 230;  // per actuator
constexpr std::size_t kSamples = 1000;
constexpr double kRateHz = 10'000.0;
const std::vector<std::string> kActuators{"ema_c1", "ema_c2"};

// Phase-a amplitude factor of test k: 1 during the baseline, then growing as Eq. 24 would
// (quadratic plus exponential), with a seeded 1 % amplitude noise.
double amplitude_a(uint64_t k, std::size_t actuator, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.01);
  const double onset = 140.0 + 15.0 * static_cast<double>(actuator);
  const double dt = std::max(0.0, static_cast<double>(k) - onset);
  return 1.0 + 2e-5 * dt * dt + 0.01 * (std::exp(0.03 * dt) - 1.0) + noise(rng);
}

std::vector<phm_PhaseCurrentWindow> make_windows() {
  std::vector<phm_PhaseCurrentWindow> out;
  std::mt19937_64 rng(2024);
  for (uint64_t k = 1; k <= kTests; ++k) {
    for (std::size_t a = 0; a < kActuators.size(); ++a) {
      phm_PhaseCurrentWindow w{};
      idl::set_string(w.actuator_id, kActuators[a]);
      idl::set_string(w.surface_id, "aileron_c");
      w.test_id = k;
      w.flight_hours = 0.75 * static_cast<double>(k);
      w.sample_rate_hz = kRateHz;
      w.role = phm_ROLE_MONITORED;
      const double amp[3] = {8.0 * amplitude_a(k, a, rng), 8.0, 8.0};
      for (auto* seq : {&w.i_a, &w.i_b, &w.i_c}) {
        seq->_buffer = static_cast<float*>(dds_alloc(sizeof(float) * kSamples));
        seq->_length = seq->_maximum = kSamples;
        seq->_release = true;
      }
      float* ph[3] = {w.i_a._buffer, w.i_b._buffer, w.i_c._buffer};
      for (int p = 0; p < 3; ++p) {
        for (std::size_t i = 0; i < kSamples; ++i) {
          const double th = 2.0 * std::numbers::pi * 100.0 * static_cast<double>(i) / kRateHz;
          ph[p][i] = static_cast<float>(amp[p] * std::cos(th - 2.0 * std::numbers::pi * p / 3.0));
        }
      }
      out.push_back(w);
    }
  }
  return out;
}

void free_windows(std::vector<phm_PhaseCurrentWindow>& ws) {
  for (auto& w : ws) dds_sample_free(&w, &phm_PhaseCurrentWindow_desc, DDS_FREE_CONTENTS);
  ws.clear();
}

using Key = std::pair<std::string, uint64_t>;

// Every sample of one topic received by the test, by key; repeats are kept to be counted.
struct Received {
  std::map<Key, std::vector<std::string>> samples;
  void add(const nlohmann::json& j) {
    samples[{j.at("actuator_id").get<std::string>(), j.at("test_id").get<uint64_t>()}].push_back(j.dump());
  }
  std::size_t repeats() const {
    std::size_t n = 0;
    for (const auto& [k, v] : samples) n += v.size() - 1;
    return n;
  }
};

struct RunResult {
  Received features, statuses, estimates;
  std::size_t kills = 0;
};

struct Kill {
  std::size_t at_window;
  std::string service;
  std::chrono::milliseconds delay;  // after that window, before the SIGKILL
};

std::vector<Kill> kill_plan(uint64_t seed) {
  // Each service twice, in turn (feature, anomaly, prognostics, feature, ...), at seeded windows
  // spread over the series, the second round after the detections.
  std::mt19937_64 rng(seed);
  const std::vector<std::string> services{"phm-feature", "phm-anomaly", "phm-prognostics"};
  std::vector<Kill> plan;
  const std::size_t n = kTests * kActuators.size();
  for (std::size_t i = 0; i < 6; ++i) {
    const std::size_t lo = n * (i + 1) / 8, hi = n * (i + 2) / 8;
    std::uniform_int_distribution<std::size_t> at(lo, hi - 1);
    std::uniform_int_distribution<int> delay(0, 40);
    plan.push_back({at(rng), services[i % 3], std::chrono::milliseconds(delay(rng))});
  }
  return plan;
}

std::vector<std::string> args(const std::string& exe, const std::filesystem::path& state) {
  std::vector<std::string> a{"--state-dir", state.string(), "--log-level", "warn"};
  if (exe != "phm-feature") a.insert(a.end(), {"--feature", "f1"});
  if (exe == "phm-prognostics") a.insert(a.end(), {"--threshold", "6.8"});  // f1 with phase a at 1.6x
  return a;
}

RunResult run(const std::vector<Kill>& plan) {
  TestBus bus;
  const auto state = bus.dir() / "state";
  std::filesystem::create_directories(state);
  dds::Subscription<phm_FeatureSample> features(bus.participant());
  dds::Subscription<phm_AnomalyStatus> statuses(bus.participant());
  dds::Subscription<phm_RulEstimate> estimates(bus.participant());
  std::map<std::string, ChildProcess*> procs;
  for (const std::string exe : {"phm-feature", "phm-anomaly", "phm-prognostics"})
    procs[exe] = &bus.start(exe, args(exe, state));
  dds::Publisher<phm_PhaseCurrentWindow> pub(bus.participant());
  RunResult out;
  auto take = [&] {
    features.reader().take_each(
        [&](const phm_FeatureSample& s, const dds_sample_info_t&) { out.features.add(json_io::to_json(s)); });
    statuses.reader().take_each(
        [&](const phm_AnomalyStatus& s, const dds_sample_info_t&) { out.statuses.add(json_io::to_json(s)); });
    estimates.reader().take_each(
        [&](const phm_RulEstimate& s, const dds_sample_info_t&) { out.estimates.add(json_io::to_json(s)); });
  };
  // All three services up and matched (the feature service on the windows; the others on features).
  const auto ready_deadline = std::chrono::steady_clock::now() + 20s;
  while (pub.writer().matched_readers() < 1 && std::chrono::steady_clock::now() < ready_deadline)
    std::this_thread::sleep_for(10ms);
  EXPECT_GE(pub.writer().matched_readers(), 1u);
  std::this_thread::sleep_for(1000ms);  // let the services' own readers match each other

  std::vector<phm_PhaseCurrentWindow> windows = make_windows();
  std::size_t next_kill = 0;
  auto next_write = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < windows.size(); ++i) {
    pub.write(windows[i]);
    next_write += 10ms;  // two actuators: 50 windows per second each
    std::this_thread::sleep_until(next_write);
    take();
    while (next_kill < plan.size() && plan[next_kill].at_window == i) {
      const Kill& k = plan[next_kill++];
      std::this_thread::sleep_for(k.delay);
      EXPECT_EQ(procs[k.service]->stop(SIGKILL), std::optional<int>(128 + SIGKILL)) << k.service;
      procs[k.service] = &bus.start(k.service, args(k.service, state));  // as systemd restarts it
      ++out.kills;
      next_write = std::chrono::steady_clock::now();
    }
  }
  free_windows(windows);
  // Drain: until every actuator has its last feature, status and estimate (or a minute passes).
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  auto complete = [&] {
    for (const std::string& a : kActuators) {
      if (!out.features.samples.count({a, kTests}) || !out.statuses.samples.count({a, kTests}) ||
          !out.estimates.samples.count({a, kTests}))
        return false;
    }
    return true;
  };
  while (!complete() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
    take();
  }
  std::this_thread::sleep_for(500ms);  // late repeats, if any, are counted too
  take();
  for (auto& [name, p] : procs) EXPECT_TRUE(p->running()) << name << " died";
  return out;
}

// Exactly one distinct sample per key, for the keys expected.
void expect_once(const Received& r, const char* what, uint64_t first_test) {
  for (const std::string& a : kActuators) {
    for (uint64_t k = first_test; k <= kTests; ++k) {
      auto it = r.samples.find({a, k});
      if (it == r.samples.end()) {
        ADD_FAILURE() << what << " missing for " << a << " test " << k;
        continue;
      }
      const std::set<std::string> distinct(it->second.begin(), it->second.end());
      EXPECT_EQ(distinct.size(), 1u) << what << " for " << a << " test " << k << " published with different contents";
    }
  }
  std::size_t expected = 0;
  for (const auto& [key, v] : r.samples) expected += (key.second >= first_test && key.second <= kTests) ? 1 : 0;
  EXPECT_EQ(r.samples.size(), expected) << what << ": samples for unexpected keys";
}

uint64_t first_estimate(const Received& r, const std::string& actuator) {
  for (const auto& [key, v] : r.samples)
    if (key.first == actuator) return key.second;
  return 0;
}

// One distinct estimate per feature from the detection on.
void expect_estimates_once(const Received& r) {
  for (const std::string& a : kActuators) {
    const uint64_t first = first_estimate(r, a);
    for (uint64_t k = first; first > 0 && k <= kTests; ++k) {
      auto it = r.samples.find({a, k});
      if (it == r.samples.end()) {
        ADD_FAILURE() << "estimate missing for " << a << " test " << k;
        continue;
      }
      const std::set<std::string> distinct(it->second.begin(), it->second.end());
      EXPECT_EQ(distinct.size(), 1u) << "estimate for " << a << " test " << k << " published with different contents";
    }
  }
}

TEST(ChainFaults, EveryServiceKilledInTurnLosesNothingAndPublishesTheUndisturbedSequence) {
  const RunResult undisturbed = run({});
  expect_once(undisturbed.features, "feature", 1);
  expect_once(undisturbed.statuses, "anomaly status", 1);
  for (const std::string& a : kActuators) {
    const uint64_t first = first_estimate(undisturbed.estimates, a);
    EXPECT_GT(first, 100u) << a << ": estimates before the baseline ended";
    EXPECT_LT(first, kTests - 10) << a << ": no detection, or too late to test the prognosis";
  }
  expect_estimates_once(undisturbed.estimates);
  EXPECT_EQ(undisturbed.features.repeats() + undisturbed.statuses.repeats() + undisturbed.estimates.repeats(), 0u);

  const std::vector<Kill> plan = kill_plan(91);
  const RunResult disturbed = run(plan);
  EXPECT_EQ(disturbed.kills, plan.size());
  expect_once(disturbed.features, "feature", 1);
  expect_once(disturbed.statuses, "anomaly status", 1);
  expect_estimates_once(disturbed.estimates);
  for (const std::string& a : kActuators) {
    const uint64_t first = first_estimate(undisturbed.estimates, a);
    EXPECT_EQ(first_estimate(disturbed.estimates, a), first) << a << ": detection at another test";
  }
  // Sample for sample the undisturbed run's contents (the first copy of each; repeats are identical).
  auto firsts = [](const Received& r) {
    std::map<Key, std::string> m;
    for (const auto& [k, v] : r.samples) m[k] = v.front();
    return m;
  };
  EXPECT_EQ(firsts(disturbed.features), firsts(undisturbed.features));
  EXPECT_EQ(firsts(disturbed.statuses), firsts(undisturbed.statuses));
  const auto ref = firsts(undisturbed.estimates), got = firsts(disturbed.estimates);
  EXPECT_EQ(got.size(), ref.size());
  for (const auto& [k, v] : ref) {
    auto it = got.find(k);
    if (it == got.end()) {
      ADD_FAILURE() << "estimate missing after the kills: " << k.first << " test " << k.second;
    } else {
      EXPECT_EQ(it->second, v) << k.first << " test " << k.second;
    }
  }
  std::cout << "[ chain ] " << disturbed.kills << " kills; repeated samples on the wire: features "
            << disturbed.features.repeats() << ", statuses " << disturbed.statuses.repeats() << ", estimates "
            << disturbed.estimates.repeats() << "; estimates " << ref.size() << "\n";
}

}  // namespace
}  // namespace phm::testing
