// feature_node.hpp: the phm-feature service: phm_phase_currents in, phm_feature out.
//
// Wiring only; the computation is phm_feature_core. Each monitored window is validated (bad input
// is rejected with a reason, counted in ServiceStatus and logged, rate-limited), turned into one
// FeatureSample, published, and its test id recorded in the state store, so a restarted service
// neither loses its test-id history nor counts a replayed window twice (docs/services/feature.md).
#pragma once

#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/feature/features.hpp"
#include "phm/feature/test_id_tracker.hpp"

#include <memory>

namespace phm::feature {

struct FeatureNodeConfig {
  ValidationLimits limits;
  FeatureOptions options;
  std::string state_dir;  // empty: no persistence (tests, ad-hoc runs)

  static FeatureNodeConfig from_json(const nlohmann::json& config);  // throws ConfigError
};

class FeatureNode {
 public:
  FeatureNode(service::ServiceRuntime& runtime, FeatureNodeConfig config);

  // Handles one sample from the bus; public for tests of the node's accounting.
  void on_window(const phm_PhaseCurrentWindow& sample, const dds_sample_info_t& info);

 private:
  void reject(const std::string& actuator, const Rejection& rejection);
  void persist();

  service::ServiceRuntime& rt_;
  FeatureNodeConfig config_;
  std::unique_ptr<state::StateStore> store_;
  TestIdTracker tracker_;
  dds_time_t started_;
  service::RateLimitedLog log_;
  dds::Subscription<phm_PhaseCurrentWindow> windows_;
  dds::Publisher<phm_FeatureSample> features_;
};

}  // namespace phm::feature
