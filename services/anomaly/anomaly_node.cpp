// anomaly_node.cpp: see anomaly_node.hpp.
#include "anomaly_node.hpp"

#include "phm/anomaly/detector_factory.hpp"
#include "phm/common/feature_field.hpp"
#include "phm/common/idl_util.hpp"
#include "phm/common/input_checks.hpp"

#include <algorithm>
#include <cmath>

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

AnomalyNodeConfig AnomalyNodeConfig::from_json(const nlohmann::json& c) {
  AnomalyNodeConfig out;
  out.feature = service::config_value<std::string>(c, "feature", out.feature);
  out.state_dir = service::config_value<std::string>(c, "state_dir", "");
  out.allowed_actuators = service::config_value<std::vector<std::string>>(c, "allowed_actuators", {});
  out.max_queued_samples = service::config_value<int32_t>(c, "max_queued_samples", out.max_queued_samples);
  if (out.max_queued_samples < 0) throw service::ConfigError("max_queued_samples must be 0 (unlimited) or positive");
  out.max_uncommitted = service::config_value<std::size_t>(c, "max_uncommitted", out.max_uncommitted);
  if (out.max_uncommitted < 1 || out.max_uncommitted > 1000) throw service::ConfigError("max_uncommitted must be 1 to 1000");
  if (c.contains("detector")) {
    Result<DetectorConfig> d = detector_config_from_json(c.at("detector"));
    if (!d) throw service::ConfigError("detector: " + d.error);
    out.detector = *d.value;
  }
  if (auto err = validate(out.detector)) throw service::ConfigError("detector: " + err->message);
  phm_FeatureSample probe{};
  if (!idl::feature_field(probe, out.feature)) throw service::ConfigError("unknown feature '" + out.feature + "'");
  return out;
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
