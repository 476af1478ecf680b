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

#include "phm/anomaly/detection_track.hpp"
#include "phm/common/processing_node.hpp"
#include "phm/common/service.hpp"

#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

namespace phm::anomaly {

class AnomalyNode {
 public:
  using Config = DetectionConfig;
  AnomalyNode(service::ServiceRuntime& runtime, DetectionConfig config);
  void on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info);

 private:
  DetectionConfig config_;
  service::ProcessingNode node_;
  std::map<std::string, DetectionTrack> tracks_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Publisher<phm_AnomalyStatus> status_;
};

}  // namespace phm::anomaly
