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
#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/common/state_writer.hpp"

#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

namespace phm::anomaly {

struct AnomalyNodeConfig {
  DetectorConfig detector;
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  std::string state_dir;
  std::vector<std::string> allowed_actuators;  // empty: any printable id
  // Resource limit of the phm_feature reader: samples received and not yet taken, at most; a full reliable
  // reader does not acknowledge the next sample (back-pressure, up to the writers upstream). 0:
  // unlimited. Safe with Cyclone 0.10 only because no writer of the chain waits for acknowledgements
  // while its consumers are merely slow (service_dds_config, --max-unacked-kib; docs/reliability.md,
  // "Bounded readers"): before that, this bound made the 200-actuator chain of bench/pipeline stop.
  int32_t max_queued_samples = 1024;
  // Processed test ids handed to the state writer and not yet committed, at most (then the loop
  // waits): well below the feature topic's replay depth (1024 per actuator, topics.hpp).
  std::size_t max_uncommitted = 256;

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
  void reject(const std::string& actuator, const std::string& key, const std::string& why);
  // Recorded as processed: in this batch, handed to the writer, or in the store.
  bool processed(const std::string& actuator, uint64_t test_id) const;
  // Hands the batch's record to the state writer (after the batch's publications).
  void flush();

  service::ServiceRuntime& rt_;
  AnomalyNodeConfig config_;
  std::unique_ptr<state::StateStore> store_;    // the loop's connection: restore, processed lookups
  std::unique_ptr<state::StateWriter> writer_;  // records on its own thread and connection
  std::map<std::string, Track> tracks_;
  std::set<std::string> dirty_;                                    // detectors changed in this batch
  std::vector<std::pair<std::string, uint64_t>> processed_in_batch_;  // test ids of this batch
  dds_time_t started_;
  service::RateLimitedLog log_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Publisher<phm_AnomalyStatus> status_;
};

}  // namespace phm::anomaly
