// anomaly_node.hpp: phm-anomaly: phm_feature in, phm_anomaly out, one detector per actuator (§5).
//
// The detector (data-driven §5.2 or particle filter §5.3, phm_anomaly_core) runs on the feature the
// configuration names. Its state per actuator and the set of processed (actuator, test id) are
// written in one transaction per sample to the state store, so a restarted service continues
// exactly where it stopped and a replayed feature is not counted twice.
#pragma once

#include "phm/anomaly/detector.hpp"
#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"

#include <map>
#include <memory>

namespace phm::anomaly {

struct AnomalyNodeConfig {
  DetectorConfig detector;
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  std::string state_dir;
  std::vector<std::string> allowed_actuators;  // empty: any printable id
  static AnomalyNodeConfig from_json(const nlohmann::json& config);  // throws service::ConfigError
};

class AnomalyNode {
 public:
  AnomalyNode(service::ServiceRuntime& runtime, AnomalyNodeConfig config);
  void on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info);

 private:
  struct Track {
    std::unique_ptr<Detector> detector;
    uint64_t last_test_id = 0;
    double last_flight_hours = 0.0;
  };
  void reject(const std::string& actuator, const std::string& key, const std::string& why);
  std::string serialize(const Track& t) const;

  service::ServiceRuntime& rt_;
  AnomalyNodeConfig config_;
  std::unique_ptr<state::StateStore> store_;
  std::map<std::string, Track> tracks_;
  dds_time_t started_;
  service::RateLimitedLog log_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Publisher<phm_AnomalyStatus> status_;
};

}  // namespace phm::anomaly
