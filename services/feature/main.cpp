// phm-feature: computes the health features of every monitored acquisition window (§4, §7).
#include "feature_node.hpp"

#include <malloc.h>

int main(int argc, char** argv) {
  // A received window is one 180 kB allocation (Cyclone's sample), above glibc's initial mmap threshold:
  // every window was mmapped, touched page by page and unmapped again. Below 4 MB they now come from
  // the heap, and up to 32 MB of freed memory is kept for the next ones instead of being returned and
  // faulted in again (the reader's queue is bounded, max_queued_windows, so this is bounded too).
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  mallopt(M_TRIM_THRESHOLD, 32 << 20);
  phm::service::ShutdownSignals signals;
  phm::service::CommonOptions common;
  std::string state_dir;
  CLI::App app{"phm-feature: phase-current windows in (phm_phase_currents), health features out (phm_feature)"};
  phm::service::add_common_options(app, common);
  app.add_option("--state-dir", state_dir, "directory of the embedded state store (overrides state_dir)");
  PHM_CLI_PARSE(app, argc, argv);
  return phm::service::guarded_main("phm-feature", [&] {
    const nlohmann::json config = phm::service::load_config(common);
    phm::service::setup_logging("phm-feature", common.log_level);
    auto node_config = phm::feature::FeatureNodeConfig::from_json(config);
    if (!state_dir.empty()) node_config.state_dir = state_dir;
    common.write_batch = true;  // the features of a batch of windows leave in one send (FeatureNode::on_windows)
    phm::service::ServiceRuntime rt("phm-feature", common, signals);
    phm::feature::FeatureNode node(rt, std::move(node_config));
    rt.ready();
    return rt.run();
  });
}
