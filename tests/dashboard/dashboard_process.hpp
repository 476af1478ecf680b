// dashboard_process.hpp: phm-dashboard as a real process on a TestBus (tests/integration/harness.hpp),
// listening on 127.0.0.1 on a free port that it writes to a file, and publishers of the topics it reads.
#pragma once

#include "harness.hpp"
#include "http_client.hpp"

#include <fstream>
#include <thread>

namespace phm::testing {

// Starts phm-dashboard with `config` (written to the bus's folder) and waits until it listens.
// Returns the HTTP port, or -1 (with a test failure) when it did not come up in 15 s.
inline int start_dashboard(TestBus& bus, const nlohmann::json& config = nlohmann::json::object(),
                           std::vector<std::string> extra = {}) {
  const auto dir = bus.dir();
  const auto config_file = dir / "dashboard.json";
  std::ofstream(config_file) << config.dump();
  const auto port_file = dir / "dashboard.port";
  std::filesystem::remove(port_file);
  std::vector<std::string> args{"--config",    config_file.string(), "--http-port", "0",
                                "--port-file", port_file.string(),   "--heartbeat", "0.2"};
  args.insert(args.end(), extra.begin(), extra.end());
  ChildProcess& child = bus.start("phm-dashboard", args);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < deadline) {
    int port = 0;
    if (std::ifstream in(port_file); in >> port && port > 0) return port;
    if (!child.running()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "phm-dashboard did not listen:\n" << child.log();
  return -1;
}

// Publishers of the dashboard's inputs, with the topics' own writer QoS.
struct BusInputs {
  explicit BusInputs(const dds::Participant& p) : feature(p), anomaly(p), rul(p), status(p), command(p) {}
  dds::Publisher<phm_FeatureSample> feature;
  dds::Publisher<phm_AnomalyStatus> anomaly;
  dds::Publisher<phm_RulEstimate> rul;
  dds::Publisher<phm_ServiceStatus> status;
  dds::Publisher<phm_TestCommand> command;

  // Waits until the dashboard's readers matched every writer (the topics are discovered).
  bool matched(std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (feature.writer().matched_readers() > 0 && anomaly.writer().matched_readers() > 0 &&
          rul.writer().matched_readers() > 0 && command.writer().matched_readers() > 0) {
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
};

// GETs `target` until `pred(json body)` holds or the timeout passes; returns the last body.
inline nlohmann::json poll_json(int port, const std::string& target,
                                const std::function<bool(const nlohmann::json&)>& pred,
                                std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json j;
  for (;;) {
    const http::Response r = http::get(port, target);
    if (r.status == 200) {
      j = nlohmann::json::parse(r.body);
      if (pred(j)) return j;
    }
    if (std::chrono::steady_clock::now() >= deadline) return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

inline const nlohmann::json* find_row(const nlohmann::json& fleet, const std::string& id) {
  for (const auto& r : fleet.at("actuators")) {
    if (r.at("actuator_id") == id) return &r;
  }
  return nullptr;
}

}  // namespace phm::testing
