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

#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/common/state_writer.hpp"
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
  TrackConfig track() const {
    TrackConfig t;
    t.prognoser = prognoser;
    t.history_size = history_size;
    t.history_threads = history_threads;
    t.history_table = history_table;
    t.model = model;
    t.exposure = exposure;
    t.future = future;
    return t;
  }
  // "model": "paper" (Eq. 24 in flight hours) or "exposure" (Eq. 7 in the flown thermal exposure, with
  // the "exposure" object: docs/services/prognostics.md, "The exposure model").
  ModelKind model = ModelKind::kPaper;
  ExposureConfig exposure{};
  std::shared_ptr<const FutureExposure> future;  // built by from_json for the exposure model
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  std::size_t history_size = 200;  // N: the last N features before detection; 0: every feature (TrackConfig)
  unsigned history_threads = 2;    // threads of a start's pass over the history: 1 or 2 (TrackConfig)
  bool history_table = true;       // the two-thread start's variates made at start-up (TrackConfig)
  std::string state_dir;
  std::vector<std::string> allowed_actuators;  // empty: any printable id
  // Resource limit of each reader (phm_feature, phm_anomaly): samples received and not yet taken, at most; a full reliable
  // reader does not acknowledge the next sample (back-pressure, up to the writers upstream). 0:
  // unlimited. Safe with Cyclone 0.10 only because no writer of the chain waits for acknowledgements
  // while its consumers are merely slow (service_dds_config, --max-unacked-kib; docs/reliability.md,
  // "Bounded readers"): before that, this bound made the 200-actuator chain of bench/pipeline stop.
  int32_t max_queued_samples = 1024;
  // Processed test ids handed to the state writer and not yet committed, at most (then the loop
  // waits): bounded well below the inputs' replay depth (1024 per actuator, topics.hpp).
  std::size_t max_uncommitted = 256;

  // Its keys (docs/services/prognostics.md, "Configuration"), and the rules between them (service::node_main).
  void declare(service::Parameters& p);
  void finish(const service::Parameters& p, service::CommonOptions& common);

 private:
  // The keys read into these; finish() turns them into the members above.
  std::string model_key_ = "paper";
  double threshold_ = 0.0;
  bool hazard_zone_given_ = false;
};

class PrognosticsNode {
 public:
  using Config = PrognosticsNodeConfig;
  PrognosticsNode(service::ServiceRuntime& runtime, PrognosticsNodeConfig config);

 private:
  void on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info);
  void on_anomaly(const phm_AnomalyStatus& s);
  void on_command(const phm_TestCommand& c);
  void handle(const std::string& actuator, const ActuatorTrack& t, const TrackResult& r);
  void publish(const std::string& actuator, const TrackOutput& o);
  // Marks the track for the batch's record (flush), with the feature's test id when it consumed one.
  void save(const std::string& actuator, const ActuatorTrack& t, std::optional<uint64_t> processed_test);
  // Hands the batch just handled to the state writer, after its publications: copies of the touched
  // tracks and the processed test ids, committed in one transaction (publish, then record).
  void flush();
  bool processed(const std::string& actuator, uint64_t test_id) const;
  void reject(const std::string& actuator, const std::string& key, const std::string& why);

  service::ServiceRuntime& rt_;
  PrognosticsNodeConfig config_;
  std::unique_ptr<state::StateStore> store_;     // the loop's connection: restore, processed lookups
  std::unique_ptr<state::StateWriter> writer_;   // records on its own thread and connection
  std::map<std::string, ActuatorTrack> tracks_;
  std::set<std::string> dirty_;                                      // tracks changed in this batch
  std::set<std::pair<std::string, uint64_t>> processed_in_batch_;    // feature test ids of this batch
  dds_time_t started_;
  service::RateLimitedLog log_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Subscription<phm_AnomalyStatus> anomaly_;
  dds::Publisher<phm_RulEstimate> rul_;
  std::optional<dds::Subscription<phm_TestCommand>> commands_;  // the exposure model only
};

}  // namespace phm::prognostics
