// processing_node.cpp: see processing_node.hpp.
#include "phm/common/processing_node.hpp"

#include "phm/common/input_checks.hpp"

#include <filesystem>
#include <limits>

namespace phm::service {

dds::Qos bounded_reader_qos(dds::Qos q, int32_t max_queued) {
  if (max_queued > 0) q.resource_limits(max_queued, DDS_LENGTH_UNLIMITED, max_queued);
  return q;
}

ProcessingNode::ProcessingNode(ServiceRuntime& rt, const ProcessingOptions& options, std::string db, std::string ns,
                               std::string marks_ns)
    : rt_(rt), options_(options), ns_(std::move(ns)), marks_ns_(std::move(marks_ns)), started_(dds_time()) {
  if (options_.state_dir.empty()) return;
  const std::filesystem::path file = std::filesystem::path(options_.state_dir) / db;
  store_ = std::make_unique<state::StateStore>(file);
  writer_ = std::make_unique<state::StateWriter>(file, options_.max_uncommitted);
}

std::size_t ProcessingNode::restore(const std::function<std::string(const std::string&, const std::string&)>& read) {
  if (!store_) return 0;
  std::size_t taken = 0;
  for (const auto& [key, text] : store_->list(ns_)) {
    const std::string why = read(key, text);
    if (why.empty()) {
      ++taken;
    } else {
      quarantine_state_row(rt_, *store_, ns_, key, why);
    }
  }
  return taken;
}

bool ProcessingNode::accept_actuator(const std::string& actuator) {
  if (auto bad = checks::check_actuator_id(actuator, options_.allowed_actuators)) {
    reject(actuator, bad->key, bad->why);
    return false;
  }
  return true;
}

bool ProcessingNode::room_for(const std::string& actuator, std::size_t size) {
  if (size < options_.max_actuators) return true;
  reject(actuator, "too_many_actuators",
         "actuator table full (max_actuators " + std::to_string(options_.max_actuators) + ")");
  return false;
}

bool ProcessingNode::processed(const std::string& actuator, uint64_t test_id) const {
  return processed_in_batch_.count({actuator, test_id}) > 0 ||
         writer_->pending_processed(marks_ns_, actuator, test_id) || store_->processed(marks_ns_, actuator, test_id);
}

bool ProcessingNode::skip_processed(const std::string& actuator, uint64_t test_id, const dds_sample_info_t& info) {
  if (!store_ || !processed(actuator, test_id)) return false;
  // Written before this process started: the transient-local replay after a restart, not bad input.
  if (!replayed(info.source_timestamp))
    reject(actuator, "repeated_test_id", "test id " + std::to_string(test_id) + " already processed");
  return true;
}

void ProcessingNode::reject(const std::string& actuator, const std::string& key, const std::string& why) {
  rt_.count_rejected(key + ": " + why);
  log_.warn(key, "rejected sample of '" + actuator + "': " + key + ": " + why);
}

void ProcessingNode::mark_dirty(const std::string& actuator) {
  if (store_) dirty_.insert(actuator);
}

void ProcessingNode::mark_processed(const std::string& actuator, uint64_t test_id) {
  if (store_) processed_in_batch_.emplace(actuator, test_id);
}

void ProcessingNode::flush(const std::function<std::function<std::string()>(const std::string&)>& snapshot) {
  if (!writer_ || (dirty_.empty() && processed_in_batch_.empty())) return;
  state::StateWriter::Batch batch;
  for (const std::string& a : dirty_) batch.put(ns_, a, snapshot(a));
  for (const auto& [actuator, test_id] : processed_in_batch_) batch.mark_processed(marks_ns_, actuator, test_id);
  dirty_.clear();
  processed_in_batch_.clear();
  writer_->commit(std::move(batch));
}

}  // namespace phm::service
