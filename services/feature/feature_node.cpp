// feature_node.cpp: see feature_node.hpp.
#include "feature_node.hpp"

#include "phm/common/idl_util.hpp"

#include <algorithm>
#include <cstring>
#include <thread>

namespace phm::feature {

namespace {
constexpr const char* kNs = "feature";
constexpr const char* kTrackerKey = "test_id_tracker";

std::size_t worker_threads(std::size_t configured) {
  if (configured > 0) return configured;
  return std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
}

dds::Qos window_reader_qos(int32_t max_queued) {
  dds::Qos q = dds::TopicTraits<phm_PhaseCurrentWindow>::reader_qos();
  if (max_queued > 0) q.resource_limits(max_queued, DDS_LENGTH_UNLIMITED, max_queued);
  return q;
}
}  // namespace

FeatureNodeConfig FeatureNodeConfig::from_json(const nlohmann::json& c) {
  using service::config_value;
  FeatureNodeConfig out;
  out.limits.min_samples = config_value<std::size_t>(c, "min_samples", out.limits.min_samples);
  out.limits.max_samples = config_value<std::size_t>(c, "max_samples", out.limits.max_samples);
  out.limits.allowed_actuators = config_value<std::vector<std::string>>(c, "allowed_actuators", {});
  out.limits.max_tracked_actuators = config_value<std::size_t>(c, "max_tracked_actuators", out.limits.max_tracked_actuators);
  out.options.v_off_v = config_value<double>(c, "v_off_v", out.options.v_off_v);
  out.options.min_cycles = config_value<double>(c, "min_cycles", out.options.min_cycles);
  out.state_dir = config_value<std::string>(c, "state_dir", "");
  out.max_queued_windows = config_value<int32_t>(c, "max_queued_windows", out.max_queued_windows);
  if (out.max_queued_windows < 0) throw service::ConfigError("max_queued_windows must be 0 (unlimited) or positive");
  out.workers = config_value<std::size_t>(c, "workers", out.workers);
  out.batch = config_value<std::size_t>(c, "batch", out.batch);
  if (out.workers > 64) throw service::ConfigError("workers must be at most 64");
  if (out.batch < 1 || out.batch > 1024) throw service::ConfigError("batch must be 1 to 1024");
  if (out.limits.min_samples < 2 || out.limits.min_samples > out.limits.max_samples) {
    throw service::ConfigError("min_samples must be at least 2 and at most max_samples");
  }
  if (!(out.options.v_off_v > 0.0)) throw service::ConfigError("v_off_v must be positive");
  return out;
}

FeatureNode::FeatureNode(service::ServiceRuntime& runtime, FeatureNodeConfig config)
    : rt_(runtime),
      config_(std::move(config)),
      tracker_(config_.limits.max_tracked_actuators),
      started_(dds_time()),
      windows_(runtime.participant(), window_reader_qos(config_.max_queued_windows)),
      features_(runtime.participant()),
      pool_(worker_threads(config_.workers)) {
  if (!config_.state_dir.empty()) {
    const std::filesystem::path db = std::filesystem::path(config_.state_dir) / "feature.db";
    store_ = std::make_unique<state::StateStore>(db);
    if (auto saved = store_->get(kNs, kTrackerKey)) {
      Result<TestIdTracker> restored = TestIdTracker::from_json(*saved);
      if (!restored) throw std::runtime_error("state store holds a corrupt test-id tracker: " + restored.error);
      tracker_ = std::move(*restored.value);
      spdlog::info("restored test-id history of {} actuators", tracker_.size());
    }
    writer_ = std::make_unique<state::StateWriter>(db);
  }
  spdlog::info("{} feature threads, batches of up to {} windows, at most {} windows queued", pool_.threads(),
               config_.batch, config_.max_queued_windows);
  rt_.on_trigger(windows_.condition(), [this] {
    // One batch per wake-up (Reader::take_batch): the loop keeps its heartbeat under a stream.
    dds::LoanedSamples<phm_PhaseCurrentWindow> batch = windows_.reader().take(config_.batch);
    std::vector<const phm_PhaseCurrentWindow*> samples(batch.size(), nullptr);
    std::vector<dds_sample_info_t> infos(batch.size());
    std::size_t valid = 0;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (!batch.valid(i)) continue;
      samples[valid] = &batch.sample(i);
      infos[valid] = batch.info(i);
      ++valid;
    }
    on_windows(samples.data(), infos.data(), valid);
  });
}

void FeatureNode::reject(const std::string& actuator, const Rejection& r) {
  const std::string reason = std::string(to_string(r.reason)) + ": " + r.message;
  rt_.count_rejected(reason);
  log_.warn(std::string(to_string(r.reason)), "rejected window of '" + actuator + "': " + reason);
}

// The tracker's text is made on the loop (a snapshot of this batch); the transaction, and SQLite's WAL
// checkpoint with its fdatasync, run on the writer's thread, off the path to the next batch's features.
// A crash before the commit re-publishes those features after the restart, identical (at-least-once on
// the wire; the anomaly service drops them by test id), as a crash between publishing and recording did.
void FeatureNode::persist() {
  if (!writer_) return;
  state::StateWriter::Batch batch;
  batch.put(kNs, kTrackerKey, [text = tracker_.to_json()] { return text; });
  writer_->commit(std::move(batch));
}

void FeatureNode::on_windows(const phm_PhaseCurrentWindow* const* samples, const dds_sample_info_t* infos,
                             std::size_t count) {
  accepted_.clear();
  std::vector<const phm_PhaseCurrentWindow*> sources;
  for (std::size_t i = 0; i < count; ++i) {
    const phm_PhaseCurrentWindow& s = *samples[i];
    rt_.count_received();
    const std::string actuator = idl::get_string(s.actuator_id);
    // A window written before this process started and already accounted for is a transient-local
    // replay after a restart, not bad input: skip it silently.
    const auto last = tracker_.last_test_id(actuator);
    if (infos[i].source_timestamp < started_ && last && s.test_id <= *last) continue;
    // Only windows in which the actuator was monitored form its feature series (§4).
    if (s.role != phm_ROLE_MONITORED) continue;

    WindowView w;
    // The sample's own storage (bounded, not necessarily terminated): lives as long as the batch's loan.
    w.actuator_id = std::string_view(s.actuator_id, strnlen(s.actuator_id, sizeof s.actuator_id));
    w.test_id = s.test_id;
    w.flight_hours = s.flight_hours;
    w.sample_rate_hz = s.sample_rate_hz;
    w.i_a = idl::view(s.i_a);
    w.i_b = idl::view(s.i_b);
    w.i_c = idl::view(s.i_c);
    w.v_a = idl::view(s.v_a);
    w.v_b = idl::view(s.v_b);
    w.v_c = idl::view(s.v_c);
    w.ihat_a = idl::view(s.ihat_a);
    w.ihat_b = idl::view(s.ihat_b);
    w.ihat_c = idl::view(s.ihat_c);
    // In the batch's order: the tracker sees the test ids as they arrived.
    if (auto rejection = validate_and_track(w, config_.limits, tracker_)) {
      reject(actuator, *rejection);
      continue;
    }
    accepted_.push_back(w);
    sources.push_back(&s);
  }
  if (accepted_.empty()) return;
  computed_.resize(accepted_.size());
  pool_.run(accepted_.size(), [this](std::size_t i) { computed_[i] = compute_features(accepted_[i], config_.options); });
  for (std::size_t i = 0; i < accepted_.size(); ++i) {
    const phm_PhaseCurrentWindow& s = *sources[i];
    const Features& f = computed_[i];
    phm_FeatureSample out{};
    idl::set_string(out.actuator_id, std::string(accepted_[i].actuator_id));
    out.test_id = s.test_id;
    out.flight_hours = s.flight_hours;
    out.f1 = f.f1;
    out.f2 = f.f2;
    out.f3 = f.f3;
    out.fv = f.fv;
    out.i_neg_a = f.i_neg_a;
    out.i_pos_a = f.i_pos_a;
    out.neg_seq_ratio = f.neg_seq_ratio;
    out.z_neg_ohm = f.z_neg_ohm;
    service::publish_output(rt_, features_, out);
    rt_.count_published();
  }
  // Publish, then record: a crash in between re-publishes the batch's features after the restart
  // (the anomaly service drops the duplicates by test id); recording first could lose them.
  persist();
}

}  // namespace phm::feature
