// processing_node.hpp: what phm-feature, phm-anomaly and phm-prognostics share around their per-sample
// handlers (in the spirit of an F Prime component base or rclcpp::Node).
//
// A processing node turns each input sample of an actuator into at most one output, exactly once across
// restarts. The skeleton owns
//   - the shared options (state_dir, max_uncommitted; allowed_actuators, max_queued_samples, max_actuators);
//   - the embedded store and its StateWriter: restore at start-up (a bad row quarantined, not a restart
//     loop), and the batch's record after its publications (publish, then record), one transaction per
//     batch on the writer's thread;
//   - the dedup of (actuator, test id) against the batch, the writer's pending marks and the store, with
//     the replay rule: a sample written before this process started and processed already is the
//     transient-local replay after a restart (skipped silently); one written after is a repeat (rejected);
//   - rejection counting (heartbeat) and rate-limited logging, the actuator-id checks and the table limit.
// The node supplies its handlers and the serialisation of its per-actuator state.
#pragma once

#include "phm/common/parameters.hpp"
#include "phm/common/processing_options.hpp"
#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/common/state_writer.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace phm::service {

// `q` with at most `max_queued` samples held by the reader (0: unlimited).
dds::Qos bounded_reader_qos(dds::Qos q, int32_t max_queued);

class ProcessingNode {
 public:
  // `db`: the store's file name in state_dir; `ns`: the namespace of the per-actuator state rows;
  // `marks_ns`: that of the processed (actuator, test id) marks.
  ProcessingNode(ServiceRuntime& rt, const ProcessingOptions& options, std::string db, std::string ns,
                 std::string marks_ns);
  ProcessingNode(const ProcessingNode&) = delete;
  ProcessingNode& operator=(const ProcessingNode&) = delete;

  ServiceRuntime& runtime() { return rt_; }
  bool persistent() const noexcept { return store_ != nullptr; }
  state::StateStore& store() { return *store_; }  // persistent() only

  // At start-up: `read(key, text)` takes each row of the state namespace and returns "" or why the row is
  // unreadable; an unreadable row is quarantined (quarantine_state_row) and the node goes on without it.
  // Returns the rows taken.
  std::size_t restore(const std::function<std::string(const std::string& key, const std::string& text)>& read);

  // The input checks, each rejecting (counted, logged) what it refuses:
  // the actuator id is printable and allowed.
  bool accept_actuator(const std::string& actuator);
  // A table of `size` actuators has room for `actuator`, a new one (max_actuators).
  bool room_for(const std::string& actuator, std::size_t size);
  // (actuator, test id) was processed before: true when the sample must be skipped (a replay after a
  // restart, silently, or a repeat, rejected). Always false without persistence.
  bool skip_processed(const std::string& actuator, uint64_t test_id, const dds_sample_info_t& info);
  // Counts and logs (rate-limited per key) one rejected sample.
  void reject(const std::string& actuator, const std::string& key, const std::string& why);
  // Logs a warning, rate-limited per key.
  void warn(const std::string& key, const std::string& message) { log_.warn(key, message); }

  // The sample was written before this process started (a transient-local replay after a restart).
  bool replayed(dds_time_t source_timestamp) const noexcept { return source_timestamp < started_; }

  // The batch's record, made by flush():
  void mark_dirty(const std::string& actuator);                        // its state row is rewritten
  void mark_processed(const std::string& actuator, uint64_t test_id);  // its test id is recorded
  // After the batch's publications: the dirty actuators' rows and the processed marks in one transaction,
  // on the writer's thread. `snapshot(actuator)` runs on the loop and returns what serialises the row
  // there (a copy of the state, not a reference to it).
  void flush(const std::function<std::function<std::string()>(const std::string& actuator)>& snapshot);

 private:
  bool processed(const std::string& actuator, uint64_t test_id) const;

  ServiceRuntime& rt_;
  ProcessingOptions options_;
  std::string ns_, marks_ns_;
  std::unique_ptr<state::StateStore> store_;    // the loop's connection: restore, processed lookups
  std::unique_ptr<state::StateWriter> writer_;  // records on its own thread and connection
  std::set<std::string> dirty_;
  std::set<std::pair<std::string, uint64_t>> processed_in_batch_;
  dds_time_t started_;
  RateLimitedLog log_;
};

}  // namespace phm::service
