// feature_node.cpp: see feature_node.hpp.
#include "feature_node.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/feature/feature_sample.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <thread>

namespace phm::feature {

namespace {
// The last accepted test id of each actuator, one row each (decimal text): a batch rewrites the rows of
// the actuators it touched, whatever the number of actuators tracked.
constexpr const char* kIdsNs = "feature/last_test_id";
// Samples per channel up to which a taken window's buffers are kept for the next batch (0.5 s at up to
// 16 kHz); the plant's windows have 5000.
constexpr uint32_t kKeptSamples = 8192;
// The stored form before: every actuator's id in one JSON document, rewritten by every batch (its cost
// grew with the fleet). Read at start-up and moved to rows, in one transaction.
constexpr const char* kNs = "feature";
constexpr const char* kTrackerKey = "test_id_tracker";

// Moves a state directory's single tracker document to one row per actuator, in one transaction (a
// crash leaves either form whole). Where a row exists as well (the document was written again by an
// older build after the move), the larger id is kept: a window is then rejected rather than counted
// twice.
void move_document_to_rows(state::StateStore& store) {
  const std::optional<std::string> saved = store.get(kNs, kTrackerKey);
  if (!saved) return;
  Result<TestIdTracker> old = TestIdTracker::from_json(*saved);
  if (!old) throw std::runtime_error("state store holds a corrupt test-id tracker: " + old.error);
  std::map<std::string, std::string> rows;
  for (auto& [actuator, text] : store.list(kIdsNs)) rows.emplace(std::move(actuator), std::move(text));
  store.transaction([&] {
    for (const auto& [actuator, test_id] : old.value->entries()) {
      const auto row = rows.find(actuator);
      const std::optional<std::uint64_t> stored = row == rows.end() ? std::nullopt : decode_test_id(row->second);
      store.put(kIdsNs, actuator, encode_test_id(stored ? std::max(*stored, test_id) : test_id));
    }
    store.erase(kNs, kTrackerKey);
  });
  spdlog::info("state: the test ids of {} actuators moved from one document to one row each", old.value->size());
}

std::size_t worker_threads(std::size_t configured) {
  if (configured > 0) return configured;
  return std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
}

// The view of a deserialised window; the spans alias its sequences.
WindowView view_of(const phm_PhaseCurrentWindow& s) {
  WindowView w;
  // The sample's own storage (bounded, not necessarily terminated).
  w.actuator_id = std::string_view(s.actuator_id, strnlen(s.actuator_id, sizeof s.actuator_id));
  w.test_id = s.test_id;
  w.flight_hours = s.flight_hours;
  w.sample_rate_hz = s.sample_rate_hz;
  const auto sequences = idl::window_sequences(s);
  const auto channels = w.channels();
  for (std::size_t c = 0; c < channels.size(); ++c) *channels[c] = idl::view(*sequences[c]);
  return w;
}

}  // namespace

FeatureNode::FeatureNode(service::ServiceRuntime& runtime, FeatureConfig config)
    : config_(std::move(config)),
      node_(runtime, config_.processing, "feature.db", kIdsNs, kIdsNs),
      tracker_(config_.limits.max_tracked_actuators),
      windows_(runtime.participant(),
               service::bounded_reader_qos(dds::TopicTraits<phm_PhaseCurrentWindow>::reader_qos(),
                                           config_.max_queued_windows)),
      taken_(config_.batch),
      inbox_(config_.batch),
      features_(runtime.participant()),
      pool_(worker_threads(config_.workers)) {
  if (node_.persistent()) move_document_to_rows(node_.store());
  node_.restore([this](const std::string& actuator, const std::string& text) -> std::string {
    const std::optional<std::uint64_t> id = decode_test_id(text);
    if (!id) return "corrupt last test id '" + text.substr(0, 64) + "'";
    tracker_.restore(actuator, *id);
    return "";
  });
  if (tracker_.size() > 0) spdlog::info("restored the last test ids of {} actuators", tracker_.size());
  if (tracker_.size() > tracker_.max_actuators()) {
    spdlog::warn("the state tracks {} actuators, above max_tracked_actuators {}: all are kept, new ones are rejected",
                 tracker_.size(), tracker_.max_actuators());
  }
  spdlog::info("{} feature threads, batches of up to {} windows, at most {} windows queued", pool_.threads(),
               config_.batch, config_.max_queued_windows);
  runtime.on_trigger(windows_.condition(), [this] {
    // One batch per wake-up: the loop keeps its heartbeat under a stream. The windows are read where
    // Cyclone received them (window_cdr.hpp); one that cannot be read in place is deserialised.
    const std::size_t taken = taken_.take(windows_.reader());
    received_.clear();
    std::size_t slot = 0;
    for (std::size_t i = 0; i < taken; ++i) {
      if (!taken_.valid(i)) continue;
      ReceivedWindow r;
      r.source_timestamp = taken_.info(i).source_timestamp;
      if (const std::optional<CdrWindow> w = read_window_cdr(taken_.bytes(i))) {
        r.view = w->view;
        r.role = w->role;
      } else if (taken_.deserialize(i, inbox_, slot)) {
        const phm_PhaseCurrentWindow& s = inbox_.sample(slot++);
        r.view = view_of(s);
        r.role = static_cast<std::uint32_t>(s.role);
      } else {
        node_.runtime().count_received();
        node_.reject("", "undecodable_sample", "Cyclone could not deserialise the window");
        continue;
      }
      received_.push_back(r);
    }
    on_windows(received_);
    // The batch's windows are released now, not at the next take. A deserialised window's buffers
    // are kept for the next batch up to kKeptSamples per channel; a larger one (up to max_samples,
    // bad input included) is freed at once, so what stays allocated is bounded by batch x 9 x
    // kKeptSamples floats (9.4 MB with the default batch of 32).
    received_.clear();
    taken_.clear();
    inbox_.release_if([](const phm_PhaseCurrentWindow& w) {
      for (const dds_sequence_float* q : idl::window_sequences(w)) {
        if (q->_maximum > kKeptSamples) return true;
      }
      return false;
    });
  });
}

void FeatureNode::reject(const std::string& actuator, const Rejection& r) {
  node_.reject(actuator, std::string(to_string(r.reason)), r.message);
}

void FeatureNode::on_windows(std::span<const ReceivedWindow> windows) {
  accepted_.clear();
  for (const ReceivedWindow& r : windows) {
    const WindowView& w = r.view;
    node_.runtime().count_received();
    const std::string actuator(w.actuator_id);
    // A window written before this process started and already accounted for is a transient-local
    // replay after a restart, not bad input: skip it silently.
    const auto last = tracker_.last_test_id(actuator);
    if (node_.replayed(r.source_timestamp) && last && w.test_id <= *last) continue;
    // Only windows in which the actuator was monitored form its feature series (§4).
    if (r.role != static_cast<std::uint32_t>(phm_ROLE_MONITORED)) continue;
    // In the batch's order: the tracker sees the test ids as they arrived.
    if (auto rejection = validate_and_track(w, config_.limits, tracker_)) {
      reject(actuator, *rejection);
      continue;
    }
    accepted_.push_back(w);
    node_.mark_dirty(actuator);
  }
  if (accepted_.empty()) return;
  computed_.resize(accepted_.size());
  pool_.run(accepted_.size(),
            [this](std::size_t i) { computed_[i] = compute_features(accepted_[i], config_.options); });
  for (std::size_t i = 0; i < accepted_.size(); ++i) {
    const WindowView& w = accepted_[i];
    const Features& f = computed_[i];
    phm_FeatureSample out{};
    idl::set_string(out.actuator_id, std::string(w.actuator_id));
    out.test_id = w.test_id;
    out.flight_hours = w.flight_hours;
    set_features(out, f);
    service::publish_output(node_.runtime(), features_, out, /*queued=*/true);
    node_.runtime().count_published();
  }
  // The batch's features leave together: one datagram for up to about 400 features instead of a send
  // (a system call and the loopback's delivery) per feature (docs/history/performance-pipeline.md).
  features_.flush();
  // Publish, then record: a crash in between re-publishes the batch's features after the restart
  // (the anomaly service drops the duplicates by test id); recording first could lose them. The rows of
  // the actuators this batch touched, with their ids after it (a snapshot, taken on the loop); the
  // transaction, and SQLite's WAL checkpoint with its fdatasync, run on the writer's thread.
  node_.flush([this](const std::string& actuator) -> state::StateWriter::Value {
    return [id = *tracker_.last_test_id(actuator)] { return encode_test_id(id); };
  });
}

}  // namespace phm::feature
