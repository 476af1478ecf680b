// prognostics_node.cpp: see prognostics_node.hpp.
#include "prognostics_node.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/feature/feature_sample.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace phm::prognostics {

namespace {
constexpr const char* kNs = "prognostics";
constexpr const char* kNsFeature = "prognostics/feature";

}  // namespace

PrognosticsNode::PrognosticsNode(service::ServiceRuntime& runtime, PrognosticsConfig config)
    : config_(std::move(config)),
      node_(runtime, config_.processing, "prognostics.db", kNs, kNsFeature),
      features_(runtime.participant(), service::bounded_reader_qos(dds::TopicTraits<phm_FeatureSample>::reader_qos(),
                                                                   config_.processing.max_queued_samples)),
      anomaly_(runtime.participant(), service::bounded_reader_qos(dds::TopicTraits<phm_AnomalyStatus>::reader_qos(),
                                                                  config_.processing.max_queued_samples)),
      rul_(runtime.participant()) {
  {
    // The start's variates (Prognoser::prepare_history_start) before the first feature rather than at it.
    const TrackConfig track = config_.track();
    if (track.history_size > 0 && track.history_table) {
      const auto t0 = std::chrono::steady_clock::now();
      Prognoser::prepare_history_start(track.prognoser, track.history_size);
      spdlog::info("history start: {} variate chunks made in {:.1f} ms",
                   Prognoser::history_start_chunks(track.prognoser, track.history_size),
                   std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  const std::size_t restored = node_.restore(
      [this](const std::string& actuator, const std::string& blob) -> std::string {
        util::Result<ActuatorTrack> t = ActuatorTrack::deserialize(config_.track(), blob);
        if (!t) return "corrupt track: " + t.error;
        tracks_.emplace(actuator, std::move(*t));
        return "";
      });
  if (restored > 0) spdlog::info("restored {} actuators", restored);
  // The state of a batch is recorded after the batch (flush): one copy of a touched track per batch on
  // the loop; its serialisation and the commit on the state writer's thread.
  runtime.on_trigger(features_.condition(), [this] {
    features_.reader().take_batch([this](const phm_FeatureSample& s, const dds_sample_info_t& i) { on_feature(s, i); });
    flush();
  });
  runtime.on_trigger(anomaly_.condition(), [this] {
    anomaly_.reader().take_batch([this](const phm_AnomalyStatus& s, const dds_sample_info_t&) { on_anomaly(s); });
    flush();
  });
  if (config_.model == ModelKind::kExposure) {
    // The segments flown, from the flight-control computer's commands (with the sequencer's replay of
    // what was commanded while this service was down).
    commands_.emplace(runtime.participant(), service::bounded_reader_qos(dds::qos::command_log_reader(),
                                                                         config_.processing.max_queued_samples));
    runtime.on_trigger(commands_->condition(), [this] {
      commands_->reader().take_batch([this](const phm_TestCommand& c, const dds_sample_info_t&) { on_command(c); });
      flush();
    });
  }
}

ActuatorTrack* PrognosticsNode::track(const std::string& actuator) {
  auto it = tracks_.find(actuator);
  if (it != tracks_.end()) return &it->second;
  if (!node_.room_for(actuator, tracks_.size())) return nullptr;
  return &tracks_.emplace(actuator, ActuatorTrack(config_.track())).first->second;
}

void PrognosticsNode::on_command(const phm_TestCommand& c) {
  node_.runtime().count_received();
  const std::string surface = idl::get_string(c.surface_id);
  const std::uint32_t n = c.segments._buffer != nullptr ? c.segments._length : 0;
  if (n > 16) return node_.reject(surface, "bad_test_command", "more segments than the IDL's bound of 16");
  std::vector<plant::ReportedSegment> segs;
  segs.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const phm_MissionSegment& m = c.segments._buffer[i];
    segs.push_back(
        plant::ReportedSegment{m.duration_h, m.ambient_start_c, m.ambient_end_c, m.load_fraction, m.mission});
  }
  if (auto why = check_segments(segs)) {
    return node_.reject(surface, "bad_test_command", "test " + std::to_string(c.test_id) + ": " + *why);
  }
  if (c.test_id == 0) return node_.reject(surface, "bad_test_command", "test id 0");
  for (const std::string& actuator : {idl::get_string(c.monitored_actuator), idl::get_string(c.opposing_actuator)}) {
    if (!node_.accept_actuator(actuator)) continue;
    ActuatorTrack* t = track(actuator);
    if (t == nullptr) continue;
    const TrackResult r = t->on_test_command(c.test_id, segs);
    handle(actuator, *t, r);
    if (r.reject == TrackReject::kFilterRefused) node_.reject(actuator, "filter_refused", r.detail);
    node_.mark_dirty(actuator);
  }
}

void PrognosticsNode::flush() {
  node_.flush([this](const std::string& a) -> state::StateWriter::Value {
    auto copy = std::make_shared<const ActuatorTrack>(tracks_.at(a));
    return [copy] { return copy->serialize(); };
  });
}

void PrognosticsNode::publish(const std::string& actuator, const TrackOutput& o) {
  const RulEstimate& e = o.estimate;
  phm_RulEstimate out{};
  idl::set_string(out.actuator_id, actuator);
  out.test_id = o.test_id;
  out.flight_hours = o.flight_hours;
  out.valid = e.valid;
  out.rul_p05_h = e.valid ? e.rul_p05_h : idl::kNaN;
  out.rul_p50_h = e.valid ? e.rul_p50_h : idl::kNaN;
  out.rul_p95_h = e.valid ? e.rul_p95_h : idl::kNaN;
  out.eol_p50_h = e.valid ? e.eol_p50_h : idl::kNaN;
  out.model_a = e.a;
  out.model_b = e.b;
  out.model_c = e.c;
  out.model_d = e.d;
  out.model_origin_h = e.origin_h;
  out.threshold = e.threshold;
  idl::set_string(out.feature, config_.feature);
  idl::set_string(out.model, std::string(to_string(config_.model)));
  out.exposure_h = e.exposure_h;
  out.log_fault_ratio = e.log_fault_ratio;
  out.rate_per_exposure_h = e.rate_per_exposure_h;
  service::publish_output(node_.runtime(), rul_, out);
  node_.runtime().count_published();
}

void PrognosticsNode::handle(const std::string& actuator, const ActuatorTrack& t, const TrackResult& r) {
  if (r.started) {
    spdlog::info("'{}': fault declared at test {}, prognosis started", actuator, t.detected_at_test());
  }
  if (r.missing_commands > 0) {
    node_.runtime().count_rejected(
        "test_command_missing: '" + actuator + "': " + std::to_string(r.missing_commands) +
        " feature(s) processed without the test command of their test (exposure not updated)");
  }
  if (r.late_commands > 0) {
    node_.runtime().count_rejected(
        "late_test_command: '" + actuator +
        "': a test command after the feature of its test (its missions count from the next feature)");
  }
  if (r.forced_releases > 0) {
    node_.warn("anomaly_status_overdue", "'" + actuator + "': " + std::to_string(r.forced_releases) +
                                             " feature(s) released without their anomaly status");
  }
  for (const TrackOutput& o : r.outputs) publish(actuator, o);
}

void PrognosticsNode::on_anomaly(const phm_AnomalyStatus& s) {
  node_.runtime().count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (!node_.accept_actuator(actuator)) return;
  if (!std::isfinite(s.confidence) || s.confidence < 0.0 || s.confidence > 1.0) {
    return node_.reject(actuator, "bad_confidence", "confidence not a finite value in [0, 1]");
  }
  if (!std::isfinite(s.flight_hours) || s.flight_hours < 0.0) {
    return node_.reject(actuator, "bad_flight_hours", "flight hours not finite or negative");
  }
  if (s.detected && !std::isfinite(s.detection_flight_hours)) {
    return node_.reject(actuator, "bad_detection_flight_hours", "a detection without finite detection flight hours");
  }
  // A status can overtake its own feature (independent topics, or a replay after a restart): it is
  // kept in the track (its test id releases the waiting features; a detection waits for its feature).
  ActuatorTrack* t = track(actuator);
  if (t == nullptr) return;
  const TrackResult r = t->on_anomaly(s.test_id, s.detected);
  handle(actuator, *t, r);
  if (r.reject == TrackReject::kFilterRefused) node_.reject(actuator, "filter_refused", r.detail);
  node_.mark_dirty(actuator);
}

void PrognosticsNode::on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info) {
  node_.runtime().count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (!node_.accept_actuator(actuator) || node_.skip_processed(actuator, s.test_id, info)) return;
  ActuatorTrack* t = track(actuator);
  if (t == nullptr) return;
  const TrackResult r = t->on_feature(s.test_id, s.flight_hours, *feature::sample_feature(s, config_.feature));
  if (r.reject != TrackReject::kNone && r.reject != TrackReject::kFilterRefused) {
    return node_.reject(actuator, std::string(to_string(r.reject)), r.detail);
  }
  handle(actuator, *t, r);
  if (r.reject == TrackReject::kFilterRefused) node_.reject(actuator, "filter_refused", r.detail);
  node_.mark_dirty(actuator);
  node_.mark_processed(actuator, s.test_id);
}

}  // namespace phm::prognostics
