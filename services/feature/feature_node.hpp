// feature_node.hpp: the phm-feature service: phm_phase_currents in, phm_feature out.
//
// Wiring only; the computation is phm_feature_core. Each monitored window is validated (bad input
// is rejected with a reason, counted in ServiceStatus and logged, rate-limited), turned into one
// FeatureSample, published, and its test id recorded in the state store, so a restarted service
// neither loses its test-id history nor counts a replayed window twice (docs/services/feature.md).
//
// One wake-up of the loop takes a batch of windows (up to `batch` of them). Validation and the test-id
// bookkeeping run in the batch's order on the loop thread; the features of the accepted windows are
// computed in parallel on a WorkerPool; they are then published in the batch's order (so per
// actuator in test-id order), and the test ids of the actuators it touched are stored once for the
// batch (one row per actuator), after its publications
// (publish, then record: a crash in between re-publishes at most that batch after the restart, and
// the anomaly service drops the duplicates by test id).
#pragma once

#include "phm/common/dds_serialized.hpp"
#include "phm/common/processing_node.hpp"
#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/common/state_writer.hpp"
#include "phm/feature/feature_config.hpp"
#include "phm/feature/features.hpp"
#include "phm/feature/test_id_tracker.hpp"
#include "phm/feature/window_cdr.hpp"
#include "worker_pool.hpp"

#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace phm::feature {

// A window taken from the bus: its view (into Cyclone's received data or a deserialised sample), its
// role and its source timestamp.
struct ReceivedWindow {
  WindowView view;
  std::uint32_t role = 0;  // phm_ActuatorRole
  dds_time_t source_timestamp = 0;
};

class FeatureNode {
 public:
  using Config = FeatureConfig;
  // The features of a batch of windows leave in one send (on_windows): Cyclone's write batching.
  static void adjust_common(service::CommonOptions& common) { common.write_batch = true; }
  FeatureNode(service::ServiceRuntime& runtime, FeatureConfig config);

  // Handles one batch of windows from the bus; public for tests of the node's accounting.
  void on_windows(std::span<const ReceivedWindow> windows);

 private:
  void reject(const std::string& actuator, const Rejection& rejection);

  FeatureConfig config_;
  service::ProcessingNode node_;
  TestIdTracker tracker_;
  dds::Subscription<phm_PhaseCurrentWindow> windows_;
  // A batch's windows as Cyclone received them (dds_takecdr), read in place (window_cdr.hpp); the
  // one that cannot be is deserialised into inbox_, kept from batch to batch (dds::SampleBuffers), so
  // that a window's nine sequences are not allocated and freed per window.
  dds::SerializedSamples taken_;
  dds::SampleBuffers<phm_PhaseCurrentWindow> inbox_;
  std::vector<ReceivedWindow> received_;
  dds::Publisher<phm_FeatureSample> features_;
  WorkerPool pool_;
  // Per batch, reused: the accepted windows and their features, in the batch's order.
  std::vector<WindowView> accepted_;
  std::vector<Features> computed_;
};

}  // namespace phm::feature
