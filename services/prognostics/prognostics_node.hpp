// prognostics_node.hpp: phm-prognostics: phm_feature and phm_anomaly in, phm_rul out (§6).
//
// Per actuator an ActuatorTrack (phm_prognostics_core) joins the two streams: when the anomaly service
// declares a detection it starts a Prognoser on the feature history and, after every later feature,
// publishes the RUL percentiles. The track's state (history, features waiting for their anomaly status,
// particles, weights, generator) and the processed test ids are written in one transaction per sample,
// so a restarted service continues the same output sequence.
#pragma once

#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/prognostics/actuator_track.hpp"

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>

namespace phm::prognostics {

struct PrognosticsNodeConfig {
  PrognoserConfig prognoser;
  TrackConfig track() const { return TrackConfig{prognoser, history_size}; }
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  std::size_t history_size = 200;  // features kept per actuator before detection
  std::string state_dir;
  std::vector<std::string> allowed_actuators;  // empty: any printable id
  static PrognosticsNodeConfig from_json(const nlohmann::json& config);  // throws service::ConfigError
};

class PrognosticsNode {
 public:
  PrognosticsNode(service::ServiceRuntime& runtime, PrognosticsNodeConfig config);

 private:
  void on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info);
  void on_anomaly(const phm_AnomalyStatus& s);
  void handle(const std::string& actuator, const ActuatorTrack& t, const TrackResult& r);
  void publish(const std::string& actuator, const TrackOutput& o);
  // Marks the track for the batch's transaction (flush), with the feature's test id when it consumed one.
  void save(const std::string& actuator, const ActuatorTrack& t, std::optional<uint64_t> processed_test);
  // One transaction for the batch just handled, after its publications: the touched tracks and the
  // processed test ids (publish, then record, as per sample before).
  void flush();
  bool processed(const std::string& actuator, uint64_t test_id) const;
  void reject(const std::string& actuator, const std::string& key, const std::string& why);

  service::ServiceRuntime& rt_;
  PrognosticsNodeConfig config_;
  std::unique_ptr<state::StateStore> store_;
  std::map<std::string, ActuatorTrack> tracks_;
  std::set<std::string> dirty_;                                      // tracks changed in this batch
  std::set<std::pair<std::string, uint64_t>> processed_in_batch_;    // feature test ids of this batch
  dds_time_t started_;
  service::RateLimitedLog log_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Subscription<phm_AnomalyStatus> anomaly_;
  dds::Publisher<phm_RulEstimate> rul_;
};

}  // namespace phm::prognostics
