// anomaly_node.cpp: see anomaly_node.hpp.
#include "anomaly_node.hpp"

#include "phm/anomaly/detector_factory.hpp"
#include "phm/common/feature_field.hpp"
#include "phm/common/idl_util.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace phm::anomaly {

namespace {
constexpr const char* kNs = "anomaly";

std::string serialize(const std::string& detector, uint64_t last_test_id, double last_flight_hours) {
  nlohmann::json j{{"detector", detector}, {"last_test_id", last_test_id}, {"last_flight_hours", last_flight_hours}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
}
}  // namespace

void AnomalyNodeConfig::declare(service::Parameters& p) {
  p.add("feature", feature, "the feature the detector runs on").check(idl::check_feature_name, "a feature name");
  processing.declare_store(p);
  processing.declare_inputs(p);
  p.add_object("detector", [this](const nlohmann::json& j) -> std::string {
    Result<DetectorConfig> d = detector_config_from_json(j);
    if (!d) return d.error;
    detector = *d.value;
    return "";
  }, "the detector and its settings (section \"The detector's keys\")", service::keys_of(to_json(DetectorConfig{})));
  p.alias("--detector", "detector.kind", "'data' (§5.2) or 'pf' (§5.3)");
}

void AnomalyNodeConfig::finish(const service::Parameters&, service::CommonOptions&) {
  if (auto err = validate(detector)) throw service::ConfigError("detector: " + err->message);
}

AnomalyNode::AnomalyNode(service::ServiceRuntime& runtime, AnomalyNodeConfig config)
    : config_(std::move(config)),
      node_(runtime, config_.processing, "anomaly.db", kNs, kNs),
      features_(runtime.participant(), service::bounded_reader_qos(dds::TopicTraits<phm_FeatureSample>::reader_qos(),
                                                                   config_.processing.max_queued_samples)),
      status_(runtime.participant()) {
  const std::size_t restored = node_.restore([this](const std::string& actuator, const std::string& blob) -> std::string {
    try {
      const nlohmann::json j = nlohmann::json::parse(blob);
      Result<std::unique_ptr<Detector>> d = deserialize_detector(j.at("detector").get<std::string>());
      if (!d) return "corrupt detector: " + d.error;
      tracks_.emplace(actuator, Track{std::move(*d.value), j.at("last_test_id").get<uint64_t>(),
                                      j.at("last_flight_hours").get<double>()});
      return "";
    } catch (const nlohmann::json::exception& e) {
      return e.what();
    }
  });
  if (restored > 0) spdlog::info("restored the detectors of {} actuators", restored);
  runtime.on_trigger(features_.condition(), [this] {
    features_.reader().take_batch([this](const phm_FeatureSample& s, const dds_sample_info_t& i) { on_feature(s, i); });
    flush();
  });
}

void AnomalyNode::flush() {
  node_.flush([this](const std::string& a) -> state::StateWriter::Value {
    const Track& t = tracks_.at(a);
    // The detector's own text on the loop (it has no copy); the JSON wrapping on the writer thread.
    return [d = t.detector->serialize(), id = t.last_test_id, h = t.last_flight_hours] { return serialize(d, id, h); };
  });
}

void AnomalyNode::on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info) {
  service::ServiceRuntime& rt = node_.runtime();
  rt.count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (!node_.accept_actuator(actuator) || node_.skip_processed(actuator, s.test_id, info)) return;
  const double value = *idl::feature_field(s, config_.feature);
  if (!std::isfinite(value)) return node_.reject(actuator, "non_finite_feature", config_.feature + " is not finite");
  if (!std::isfinite(s.flight_hours) || s.flight_hours < 0.0) {
    return node_.reject(actuator, "bad_flight_hours", "flight hours not finite or negative");
  }
  auto it = tracks_.find(actuator);
  if (it == tracks_.end()) {
    if (!node_.room_for(actuator, tracks_.size())) return;
    Result<std::unique_ptr<Detector>> d = make_detector(config_.detector);
    if (!d) throw std::logic_error("validated detector config refused: " + d.error);
    it = tracks_.emplace(actuator, Track{std::move(*d.value), 0, 0.0}).first;
  } else {
    if (s.test_id <= it->second.last_test_id) {
      return node_.reject(actuator, s.test_id == it->second.last_test_id ? "repeated_test_id" : "out_of_order_test_id",
                          "test id " + std::to_string(s.test_id) + " after " + std::to_string(it->second.last_test_id));
    }
    if (s.flight_hours < it->second.last_flight_hours) {
      return node_.reject(actuator, "time_went_backwards", "flight hours decreased");
    }
  }
  Track& t = it->second;
  const AnomalyResult r = t.detector->observe(value, s.flight_hours);
  t.last_test_id = s.test_id;
  t.last_flight_hours = s.flight_hours;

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
