// anomaly_node.cpp: see anomaly_node.hpp.
#include "anomaly_node.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/feature/feature_sample.hpp"

namespace phm::anomaly {

namespace {
constexpr const char* kNs = "anomaly";
}  // namespace

AnomalyNode::AnomalyNode(service::ServiceRuntime& runtime, DetectionConfig config)
    : config_(std::move(config)),
      node_(runtime, config_.processing, "anomaly.db", kNs, kNs),
      features_(runtime.participant(), service::bounded_reader_qos(dds::TopicTraits<phm_FeatureSample>::reader_qos(),
                                                                   config_.processing.max_queued_samples)),
      status_(runtime.participant()) {
  const std::size_t restored = node_.restore(
      [this](const std::string& actuator, const std::string& blob) -> std::string {
        Result<DetectionTrack> t = DetectionTrack::deserialize(blob);
        if (!t) return t.error;
        tracks_.emplace(actuator, std::move(*t));
        return "";
      });
  if (restored > 0) spdlog::info("restored the detectors of {} actuators", restored);
  runtime.on_trigger(features_.condition(), [this] {
    features_.reader().take_batch([this](const phm_FeatureSample& s, const dds_sample_info_t& i) { on_feature(s, i); });
    node_.flush([this](const std::string& a) { return tracks_.at(a).snapshot(); });
  });
}

void AnomalyNode::on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info) {
  service::ServiceRuntime& rt = node_.runtime();
  rt.count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (!node_.accept_actuator(actuator) || node_.skip_processed(actuator, s.test_id, info)) return;
  const double value = *feature::sample_feature(s, config_.feature);
  if (auto bad = DetectionTrack::check(s.flight_hours, value, config_.feature))
    return node_.reject(actuator, bad->key, bad->why);
  auto it = tracks_.find(actuator);
  if (it == tracks_.end()) {
    if (!node_.room_for(actuator, tracks_.size())) return;
    it = tracks_.emplace(actuator, DetectionTrack(config_.detector)).first;
  }
  const DetectionTrack::Step step = it->second.on_feature(s.test_id, s.flight_hours, value);
  if (step.refusal) return node_.reject(actuator, step.refusal->key, step.refusal->why);
  const AnomalyResult& r = *step.status;
  phm_AnomalyStatus out{};
  idl::set_string(out.actuator_id, actuator);
  out.test_id = s.test_id;
  out.flight_hours = s.flight_hours;
  out.confidence = r.confidence;
  out.detected = r.detected;
  out.detection_flight_hours = r.detection_flight_hours;
  idl::set_string(out.detector, std::string(to_string(config_.detector.kind)));
  idl::set_string(out.feature, config_.feature);
  service::publish_output(rt, status_, out);
  rt.count_published();
  node_.mark_dirty(actuator);
  node_.mark_processed(actuator, s.test_id);
}

}  // namespace phm::anomaly
