// anomaly_node.hpp: phm-anomaly: phm_feature in, phm_anomaly out, one detector per actuator (§5).
//
// The detector (data-driven §5.2 or particle filter §5.3, phm_anomaly_core) runs on the feature the
// configuration names. Its state per actuator and the set of processed (actuator, test id) are
// recorded after the batch's publications (publish, then record) by a StateWriter on its own thread,
// one transaction per batch: the SQLite commit and its WAL checkpoints stay off the loop. A restarted
// service continues exactly where it stopped (what was published but not yet recorded is re-delivered
// by the transient-local replay and republished identically) and a replayed feature is not counted
// twice. The feature reader is bounded (max_queued_samples, 1024).
#pragma once

#include "phm/anomaly/detector.hpp"
#include "phm/common/processing_node.hpp"
#include "phm/common/service.hpp"

#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

namespace phm::anomaly {

struct AnomalyNodeConfig {
  DetectorConfig detector;
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  service::ProcessingOptions processing;

  // Its keys (docs/services/anomaly.md, "Configuration"), and the rules between them (service::node_main).
  void declare(service::Parameters& p);
  void finish(const service::Parameters& p, service::CommonOptions& common);
};

class AnomalyNode {
 public:
  using Config = AnomalyNodeConfig;
  AnomalyNode(service::ServiceRuntime& runtime, AnomalyNodeConfig config);
  void on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info);

 private:
  struct Track {
    std::unique_ptr<Detector> detector;
    uint64_t last_test_id = 0;
    double last_flight_hours = 0.0;
  };
  // Hands the batch's record to the state writer (after the batch's publications).
  void flush();

  AnomalyNodeConfig config_;
  service::ProcessingNode node_;
  std::map<std::string, Track> tracks_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Publisher<phm_AnomalyStatus> status_;
};

}  // namespace phm::anomaly
