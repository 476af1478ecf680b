// phm-dashboard: the fleet dashboard. Reads the durable topics (phm_feature, phm_anomaly, phm_rul,
// phm_service_status, and phm_test_command for the surfaces) and serves over HTTP the fleet page, an
// actuator page per actuator, live updates (Server-Sent Events), a JSON API and Prometheus metrics.
//
//   phm-dashboard [--http-address 127.0.0.1] [--http-port 8080 | 0] [--port-file FILE] [--config FILE]
//
// Configuration keys, API and failure modes: docs/services/dashboard.md.
#include "dashboard_node.hpp"

int main(int argc, char** argv) {
  using namespace phm;
  service::ShutdownSignals signals;
  service::CommonOptions common;
  std::optional<std::string> address;
  std::optional<int> port;
  std::string port_file;
  CLI::App app{"phm-dashboard: the fleet's health and RUL on a web page, a JSON API and Prometheus metrics"};
  service::add_common_options(app, common);
  app.add_option("--http-address", address, "address to listen on (configuration key http_address; 127.0.0.1)");
  app.add_option("--http-port", port, "port to listen on, 0 for any free one (http_port; 8080)")->check(CLI::Range(0, 65535));
  app.add_option("--port-file", port_file, "write the port listened on to this file once listening");
  PHM_CLI_PARSE(app, argc, argv);
  return service::guarded_main("phm-dashboard", [&] {
    dashboard::DashboardOptions o = dashboard::dashboard_options(service::load_config(common));
    if (address) o.http_address = *address;
    if (port) o.http_port = *port;
    o.port_file = port_file;
    service::setup_logging("phm-dashboard", common.log_level);
    service::ServiceRuntime rt("phm-dashboard", common, signals);
    dashboard::DashboardNode node(rt, std::move(o));
    rt.ready();
    return rt.run();
  });
}
