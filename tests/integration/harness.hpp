// harness.hpp: multi-process integration tests on loopback.
//
// ChildProcess starts a real executable; the child gets PR_SET_PDEATHSIG(SIGKILL), so it dies with
// the test process even when the test crashes or is killed by ctest's timeout, and the destructor
// kills and reaps it when a test fails early. Its stdout and stderr go to a log file in the test's
// own scratch directory, printed when the test fails. TestBus gives a test its own DDS domain (from
// PHM_TEST_DOMAIN, set uniquely per test executable by CMake) with the loopback Cyclone config, and
// a participant in the test process to observe the topics: tests wait for DDS samples, never for
// log lines.
#pragma once

#include "phm/common/child_process.hpp"
#include "phm/common/dds.hpp"
#include "phm/common/json_io.hpp"
#include "phm/common/topics.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace phm::testing {

// Where the build put the executables (set by CMake).
std::filesystem::path bin_dir();
// The Cyclone config the tests use (deploy/dds/cyclone-loopback.xml).
std::string dds_config_uri();
uint32_t test_domain();

// A real executable in its own process (phm/common/child_process.hpp), killed with the test.
using ChildProcess = process::ChildProcess;

class TestBus {
 public:
  // `dds_config`: the Cyclone configuration of this process's participant and of every child started
  // here (the loopback one, or it with a fragment appended).
  explicit TestBus(std::string dds_config = dds_config_uri());
  ~TestBus();
  uint32_t domain() const { return domain_; }
  const dds::Participant& participant() const { return participant_; }
  const std::filesystem::path& dir() const { return dir_; }

  // Starts one of the project's executables with --domain and --dds-config of this bus.
  ChildProcess& start(const std::string& executable, std::vector<std::string> args = {});
  std::deque<ChildProcess>& children() { return children_; }

 private:
  uint32_t domain_;
  std::string dds_config_;
  std::filesystem::path dir_;
  dds::Participant participant_;
  std::deque<ChildProcess> children_;  // deque: references from start() stay valid
};

// Takes samples of T from `sub` until `done(samples)` is true or the timeout passes; returns the
// samples as JSON (deep copies, so they outlive the loan). Valid samples only.
template <typename T>
std::vector<nlohmann::json> collect(dds::Subscription<T>& sub, std::chrono::milliseconds timeout,
                                    const std::function<bool(const std::vector<nlohmann::json>&)>& done,
                                    const dds::Participant& participant) {
  std::vector<nlohmann::json> got;
  dds::WaitSet ws(participant);
  ws.attach(sub.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done(got)) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    ws.wait(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(100)));
    sub.reader().take_each([&](const T& s, const dds_sample_info_t&) { got.push_back(json_io::to_json(s)); });
  }
  return got;
}

template <typename T>
std::vector<nlohmann::json> collect_n(dds::Subscription<T>& sub, std::size_t n, std::chrono::milliseconds timeout,
                                      const dds::Participant& participant) {
  return collect<T>(
      sub, timeout, [n](const auto& v) { return v.size() >= n; }, participant);
}

// Reads ServiceStatus until `count` services of `instance` are ACTIVE or the timeout passes; returns
// the names of those seen ACTIVE.
std::set<std::string> active_services(dds::Subscription<phm_ServiceStatus>& sub, const std::string& instance,
                                      std::size_t count, std::chrono::milliseconds timeout,
                                      const dds::Participant& participant);

// A late joiner's view: reads (as a dashboard with KEEP_LAST 1 does) until every key in `keys` has
// reached `last_test_id` or the timeout passes; returns the newest test id seen per key.
template <typename T>
std::map<std::string, uint64_t> newest_per_key(dds::Subscription<T>& sub, const std::vector<std::string>& keys,
                                               uint64_t last_test_id, std::chrono::milliseconds timeout,
                                               const dds::Participant& participant) {
  std::map<std::string, uint64_t> newest;
  collect<T>(
      sub, timeout,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          uint64_t& n = newest[j.at("actuator_id").get<std::string>()];
          n = std::max<uint64_t>(n, j.at("test_id").get<uint64_t>());
        }
        for (const auto& k : keys)
          if (newest[k] < last_test_id) return false;
        return true;
      },
      participant);
  return newest;
}

// The owned data of one acquisition window; to_sample() lends it to a phm_PhaseCurrentWindow for one
// write.
struct TestWindow {
  std::string actuator = "ema_it1";
  uint64_t test_id = 0;
  double flight_hours = 0.0;
  double sample_rate_hz = 10000.0;
  phm_ActuatorRole role = phm_ROLE_MONITORED;
  std::vector<float> i[3], v[3], ihat[3];

  phm_PhaseCurrentWindow to_sample() const;
};

// A balanced three-phase window at 200 Hz (5 cycles in 250 samples at 10 kHz), phase a scaled by
// `imbalance`, with voltages and theoretical currents of the same length.
TestWindow valid_window(uint64_t test_id, std::size_t n = 250, double imbalance = 1.02);

// Prints every child's log when the current test has failed.
void dump_logs_on_failure(TestBus& bus);

}  // namespace phm::testing
