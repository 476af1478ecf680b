// phm-anomaly: per-actuator anomaly detection on the health feature, with a stated confidence (§5).
#include "anomaly_node.hpp"

int main(int argc, char** argv) {
  phm::service::ShutdownSignals signals;
  phm::service::CommonOptions common;
  std::string state_dir, feature, detector;
  CLI::App app{"phm-anomaly: health features in (phm_feature), detection status out (phm_anomaly)"};
  phm::service::add_common_options(app, common);
  app.add_option("--state-dir", state_dir, "directory of the embedded state store (overrides state_dir)");
  app.add_option("--feature", feature, "feature the detector runs on (overrides feature)");
  app.add_option("--detector", detector, "'data' (§5.2) or 'pf' (§5.3) (overrides detector.kind)");
  PHM_CLI_PARSE(app, argc, argv);
  return phm::service::guarded_main("phm-anomaly", [&] {
    nlohmann::json config = phm::service::load_config(common);
    phm::service::setup_logging("phm-anomaly", common.log_level);
    if (!feature.empty()) config["feature"] = feature;
    if (!state_dir.empty()) config["state_dir"] = state_dir;
    if (!detector.empty()) config["detector"]["kind"] = detector;
    auto node_config = phm::anomaly::AnomalyNodeConfig::from_json(config);
    phm::service::ServiceRuntime rt("phm-anomaly", common, signals);
    phm::anomaly::AnomalyNode node(rt, std::move(node_config));
    rt.ready();
    return rt.run();
  });
}
