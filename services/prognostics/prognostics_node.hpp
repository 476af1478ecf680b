// prognostics_node.hpp: phm-prognostics: phm_feature and phm_anomaly in, phm_rul out (§6).
//
// Per actuator an ActuatorTrack (phm_prognostics_core) joins the two streams: when the anomaly service
// declares a detection it starts a Prognoser on the feature history and, after every later feature,
// publishes the RUL percentiles. The track's state (history, features waiting for their anomaly status,
// particles, weights, generator) and the processed test ids of a batch are recorded after the batch's
// publications (publish, then record), by a StateWriter on its own thread: the loop copies the touched
// tracks and goes on, the writer serialises the copies and commits them in one transaction, so the
// SQLite commit and its periodic WAL checkpoint (fdatasync) stay off the path from a status to its
// estimate. A restarted service continues the same output sequence: what was published but not yet
// recorded is re-delivered by the inputs' transient-local replay and republished identically.
// Both readers are bounded (max_queued_samples, 1024).
#pragma once

#include "phm/common/processing_node.hpp"
#include "phm/common/service.hpp"
#include "phm/prognostics/actuator_track.hpp"
#include "phm/prognostics/prognostics_config.hpp"

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>

namespace phm::prognostics {

class PrognosticsNode {
 public:
  using Config = PrognosticsConfig;
  PrognosticsNode(service::ServiceRuntime& runtime, PrognosticsConfig config);

 private:
  void on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info);
  void on_anomaly(const phm_AnomalyStatus& s);
  void on_command(const phm_TestCommand& c);
  void handle(const std::string& actuator, const ActuatorTrack& t, const TrackResult& r);
  void publish(const std::string& actuator, const TrackOutput& o);
  // The actuator's track, made when new (nullptr, rejected, when the table is full).
  ActuatorTrack* track(const std::string& actuator);
  // Hands the batch just handled to the state writer, after its publications: copies of the touched
  // tracks and the processed test ids, committed in one transaction (publish, then record).
  void flush();

  PrognosticsConfig config_;
  service::ProcessingNode node_;
  std::map<std::string, ActuatorTrack> tracks_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Subscription<phm_AnomalyStatus> anomaly_;
  dds::Publisher<phm_RulEstimate> rul_;
  std::optional<dds::Subscription<phm_TestCommand>> commands_;  // the exposure model only
};

}  // namespace phm::prognostics
