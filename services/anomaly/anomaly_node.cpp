// anomaly_node.cpp: see anomaly_node.hpp.
#include "anomaly_node.hpp"

#include "phm/anomaly/detector_factory.hpp"
#include "phm/common/feature_field.hpp"
#include "phm/common/idl_util.hpp"
#include "phm/common/input_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace phm::anomaly {

namespace {
constexpr const char* kNs = "anomaly";
constexpr std::size_t kMaxActuators = 4096;

dds::Qos feature_reader_qos(int32_t max_queued) {
  dds::Qos q = dds::TopicTraits<phm_FeatureSample>::reader_qos();
  if (max_queued > 0) q.resource_limits(max_queued, DDS_LENGTH_UNLIMITED, max_queued);
  return q;
}

std::string serialize(const std::string& detector, uint64_t last_test_id, double last_flight_hours) {
  nlohmann::json j{{"detector", detector}, {"last_test_id", last_test_id}, {"last_flight_hours", last_flight_hours}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
}
}  // namespace

void AnomalyNodeConfig::declare(service::Parameters& p) {
  p.add("feature", feature, "the feature the detector runs on").check(idl::check_feature_name, "a feature name");
  p.add("state_dir", state_dir, "directory of the embedded state store (\"\": no persistence)");
  p.add("allowed_actuators", allowed_actuators, "actuator ids accepted ([]: any printable id)");
  p.add("max_queued_samples", max_queued_samples, "features received and not yet taken, at most (0: unlimited)")
      .range(0, std::numeric_limits<int32_t>::max());
  p.add("max_uncommitted", max_uncommitted, "processed test ids not yet committed to the store, at most").range(1, 1000);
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
    : rt_(runtime),
      config_(std::move(config)),
      started_(dds_time()),
      features_(runtime.participant(), feature_reader_qos(config_.max_queued_samples)),
      status_(runtime.participant()) {
  if (!config_.state_dir.empty()) {
    const std::filesystem::path db = std::filesystem::path(config_.state_dir) / "anomaly.db";
    store_ = std::make_unique<state::StateStore>(db);
    writer_ = std::make_unique<state::StateWriter>(db, config_.max_uncommitted);
    for (const auto& [actuator, blob] : store_->list(kNs)) {
      std::string why;
      try {
        const nlohmann::json j = nlohmann::json::parse(blob);
        Result<std::unique_ptr<Detector>> d = deserialize_detector(j.at("detector").get<std::string>());
        if (d) {
          Track t;
          t.detector = std::move(*d.value);
          t.last_test_id = j.at("last_test_id").get<uint64_t>();
          t.last_flight_hours = j.at("last_flight_hours").get<double>();
          tracks_.emplace(actuator, std::move(t));
        } else {
          why = "corrupt detector: " + d.error;
        }
      } catch (const nlohmann::json::exception& e) {
        why = e.what();
      }
      if (!why.empty()) service::quarantine_state_row(rt_, *store_, kNs, actuator, why);
    }
    if (!tracks_.empty()) spdlog::info("restored the detectors of {} actuators", tracks_.size());
  }
  rt_.on_trigger(features_.condition(), [this] {
    features_.reader().take_batch([this](const phm_FeatureSample& s, const dds_sample_info_t& i) { on_feature(s, i); });
    flush();
  });
}

bool AnomalyNode::processed(const std::string& actuator, uint64_t test_id) const {
  const std::pair<std::string, uint64_t> key{actuator, test_id};
  return std::find(processed_in_batch_.begin(), processed_in_batch_.end(), key) != processed_in_batch_.end() ||
         writer_->pending_processed(kNs, actuator, test_id) || store_->processed(kNs, actuator, test_id);
}

void AnomalyNode::flush() {
  if (!writer_ || (dirty_.empty() && processed_in_batch_.empty())) return;
  state::StateWriter::Batch batch;
  for (const std::string& a : dirty_) {
    const Track& t = tracks_.at(a);
    // The detector's own text on the loop (it has no copy); the JSON wrapping on the writer thread.
    batch.put(kNs, a, [d = t.detector->serialize(), id = t.last_test_id, h = t.last_flight_hours] {
      return serialize(d, id, h);
    });
  }
  for (auto& [actuator, test_id] : processed_in_batch_) batch.mark_processed(kNs, std::move(actuator), test_id);
  dirty_.clear();
  processed_in_batch_.clear();
  writer_->commit(std::move(batch));
}

void AnomalyNode::reject(const std::string& actuator, const std::string& key, const std::string& why) {
  rt_.count_rejected(key + ": " + why);
  log_.warn(key, "rejected feature of '" + actuator + "': " + key + ": " + why);
}

void AnomalyNode::on_feature(const phm_FeatureSample& s, const dds_sample_info_t& info) {
  rt_.count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (auto bad = checks::check_actuator_id(actuator, config_.allowed_actuators)) return reject(actuator, bad->key, bad->why);
  if (store_ && processed(actuator, s.test_id)) {
    // Written before this process started: the transient-local replay after a restart, not bad input.
    if (info.source_timestamp < started_) return;
    return reject(actuator, "repeated_test_id", "test id " + std::to_string(s.test_id) + " already processed");
  }
  const double value = *idl::feature_field(s, config_.feature);
  if (!std::isfinite(value)) return reject(actuator, "non_finite_feature", config_.feature + " is not finite");
  if (!std::isfinite(s.flight_hours) || s.flight_hours < 0.0) {
    return reject(actuator, "bad_flight_hours", "flight hours not finite or negative");
  }
  auto it = tracks_.find(actuator);
  if (it == tracks_.end()) {
    if (tracks_.size() >= kMaxActuators) return reject(actuator, "too_many_actuators", "actuator table full");
    Result<std::unique_ptr<Detector>> d = make_detector(config_.detector);
    if (!d) throw std::logic_error("validated detector config refused: " + d.error);
    it = tracks_.emplace(actuator, Track{std::move(*d.value), 0, 0.0}).first;
  } else {
    if (s.test_id <= it->second.last_test_id) {
      return reject(actuator, s.test_id == it->second.last_test_id ? "repeated_test_id" : "out_of_order_test_id",
                    "test id " + std::to_string(s.test_id) + " after " + std::to_string(it->second.last_test_id));
    }
    if (s.flight_hours < it->second.last_flight_hours) {
      return reject(actuator, "time_went_backwards", "flight hours decreased");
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
  service::publish_output(rt_, status_, out);
  rt_.count_published();
  if (store_) {
    dirty_.insert(actuator);
    processed_in_batch_.emplace_back(actuator, s.test_id);
  }
}

}  // namespace phm::anomaly
