// phm-prognostics: RUL percentiles per actuator from detection on (§6).
#include "prognostics_node.hpp"

int main(int argc, char** argv) {
  phm::service::ShutdownSignals signals;
  phm::service::CommonOptions common;
  std::string state_dir, feature;
  double threshold = 0.0;
  CLI::App app{"phm-prognostics: features and detections in, RUL percentiles out (phm_rul)"};
  phm::service::add_common_options(app, common);
  app.add_option("--state-dir", state_dir, "directory of the embedded state store (overrides state_dir)");
  app.add_option("--feature", feature, "feature to predict on (overrides feature)");
  app.add_option("--threshold", threshold, "failure threshold on the feature (overrides threshold)");
  PHM_CLI_PARSE(app, argc, argv);
  return phm::service::guarded_main("phm-prognostics", [&] {
    nlohmann::json config = phm::service::load_config(common);
    phm::service::setup_logging("phm-prognostics", common.log_level);
    if (!feature.empty()) config["feature"] = feature;
    if (!state_dir.empty()) config["state_dir"] = state_dir;
    if (threshold != 0.0) config["threshold"] = threshold;
    auto node_config = phm::prognostics::PrognosticsNodeConfig::from_json(config);
    phm::service::ServiceRuntime rt("phm-prognostics", common, signals);
    phm::prognostics::PrognosticsNode node(rt, std::move(node_config));
    rt.ready();
    return rt.run();
  });
}
