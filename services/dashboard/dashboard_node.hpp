// dashboard_node.hpp: phm-dashboard's node. Its constructor does the wiring: DDS readers of the
// durable topics on the service loop, fed into a FleetModel, and an HTTP server (cpp-httplib, on its
// own threads) that serves the pages, the JSON API, the live updates (Server-Sent Events) and
// /metrics from that model. The loop never waits for HTTP: it takes the model's mutex only to apply
// a batch of samples, and hands each update to an EventHub that never blocks (bounded per-client
// queues). Keys and failure modes: docs/services/dashboard.md.
#pragma once

#include "phm/common/service.hpp"
#include "phm/dashboard/event_hub.hpp"
#include "phm/dashboard/fleet_model.hpp"

#include <memory>
#include <string>

namespace phm::dashboard {

struct DashboardOptions {
  std::string http_address = "127.0.0.1";
  int http_port = 8080;   // 0: any free port (printed and logged, and written to port_file)
  std::string port_file;  // when set, the bound port is written there once listening
  std::string chart_js = "/usr/share/javascript/chart.js/chart.min.js";  // Debian libjs-chart.js
  ModelOptions model;
  EventHub::Options sse;  // max_sse_clients, sse_queue_depth
  double sse_keepalive_s = 10.0;
  int replay_depth = 1024;       // samples per actuator the readers keep (the transient-local replay)
  std::size_t http_threads = 8;  // threads for plain requests, besides one per live connection
  std::size_t max_body_bytes = 16384;

  // Its keys (docs/services/dashboard.md, "Configuration"), and the rules between them (service::node_main).
  void declare(service::Parameters& p);
  void finish(const service::Parameters& p, service::CommonOptions& common);
};

class DashboardNode {
 public:
  using Config = DashboardOptions;
  DashboardNode(service::ServiceRuntime& rt, DashboardOptions options);
  ~DashboardNode();
  DashboardNode(const DashboardNode&) = delete;
  DashboardNode& operator=(const DashboardNode&) = delete;

  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;  // keeps httplib.h out of this header
};

}  // namespace phm::dashboard
