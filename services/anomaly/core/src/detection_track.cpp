// detection_track.cpp: see detection_track.hpp.
#include "phm/anomaly/detection_track.hpp"

#include "phm/anomaly/detector_factory.hpp"
#include "phm/feature/features.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

namespace phm::anomaly {

void DetectionConfig::declare(service::Parameters& p) {
  p.add("feature", feature, "the feature the detector runs on").check(feature::check_feature_name, "a feature name");
  processing.declare_store(p);
  processing.declare_inputs(p);
  p.add_object(
      "detector",
      [this](const nlohmann::json& j) -> std::string {
        Result<DetectorConfig> d = detector_config_from_json(j);
        if (!d) return d.error;
        detector = *d.value;
        return "";
      },
      "the detector and its settings (section \"The detector's keys\")", service::keys_of(to_json(DetectorConfig{})));
  p.alias("--detector", "detector.kind", "'data' (§5.2) or 'pf' (§5.3)");
}

void DetectionConfig::finish(const service::Parameters&) {
  if (auto err = validate(detector)) throw service::ConfigError("detector: " + err->message);
}

DetectionTrack::DetectionTrack(const DetectorConfig& config) {
  Result<std::unique_ptr<Detector>> d = make_detector(config);
  if (!d) throw std::logic_error("validated detector config refused: " + d.error);
  detector_ = std::move(*d.value);
}

std::optional<Refusal> DetectionTrack::check(double flight_hours, double value, const std::string& feature) {
  if (!std::isfinite(value)) return Refusal{"non_finite_feature", feature + " is not finite"};
  if (!std::isfinite(flight_hours) || flight_hours < 0.0) {
    return Refusal{"bad_flight_hours", "flight hours not finite or negative"};
  }
  return std::nullopt;
}

DetectionTrack::Step DetectionTrack::on_feature(uint64_t test_id, double flight_hours, double value) {
  if (observed_) {
    if (test_id <= last_test_id_) {
      return Step{std::nullopt,
                  Refusal{test_id == last_test_id_ ? "repeated_test_id" : "out_of_order_test_id",
                          "test id " + std::to_string(test_id) + " after " + std::to_string(last_test_id_)}};
    }
    if (flight_hours < last_flight_hours_)
      return Step{std::nullopt, Refusal{"time_went_backwards", "flight hours decreased"}};
  }
  const AnomalyResult r = detector_->observe(value, flight_hours);
  last_test_id_ = test_id;
  last_flight_hours_ = flight_hours;
  observed_ = true;
  return Step{r, std::nullopt};
}

std::function<std::string()> DetectionTrack::snapshot() const {
  return [d = detector_->serialize(), id = last_test_id_, h = last_flight_hours_] {
    const nlohmann::json j{{"detector", d}, {"last_test_id", id}, {"last_flight_hours", h}};
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
  };
}

Result<DetectionTrack> DetectionTrack::deserialize(const std::string& text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    Result<std::unique_ptr<Detector>> d = deserialize_detector(j.at("detector").get<std::string>());
    if (!d) return Result<DetectionTrack>::failure("corrupt detector: " + d.error);
    DetectionTrack t;
    t.detector_ = std::move(*d.value);
    t.last_test_id_ = j.at("last_test_id").get<uint64_t>();
    t.last_flight_hours_ = j.at("last_flight_hours").get<double>();
    t.observed_ = true;
    return t;
  } catch (const nlohmann::json::exception& e) {
    return Result<DetectionTrack>::failure(e.what());
  }
}

}  // namespace phm::anomaly
