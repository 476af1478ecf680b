// phm-dashboard: the fleet dashboard. Reads the durable topics (phm_feature, phm_anomaly, phm_rul,
// phm_service_status, and phm_test_command for the surfaces) and serves over HTTP the fleet page, an
// actuator page per actuator, live updates (Server-Sent Events), a JSON API and Prometheus metrics.
// Configuration keys, API and failure modes: docs/services/dashboard.md.
#include "dashboard_node.hpp"

int main(int argc, char** argv) {
  return phm::service::node_main<phm::dashboard::DashboardNode>(
      "phm-dashboard", "phm-dashboard: the fleet's health and RUL on a web page, a JSON API and Prometheus metrics",
      argc, argv);
}
