// detection_track.hpp: phm-anomaly's rules for one actuator, and the service's configuration, without DDS:
// the service (services/anomaly/anomaly_node.cpp) and phm-eval run the same code.
#pragma once

#include "phm/anomaly/detector.hpp"
#include "phm/anomaly/detector_config.hpp"
#include "phm/anomaly/result.hpp"
#include "phm/common/parameters.hpp"
#include "phm/common/processing_options.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace phm::anomaly {

// phm-anomaly's configuration: its keys (docs/services/anomaly.md, "Configuration keys").
struct DetectionConfig {
  DetectorConfig detector;
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  service::ProcessingOptions processing;

  void declare(service::Parameters& p);
  // The rules between the keys; throws service::ConfigError.
  void finish(const service::Parameters& p);
};

// Why a feature sample is refused: the key counted in the heartbeat, and a sentence.
struct Refusal {
  std::string key;
  std::string why;
};

// One actuator's detector and the order of its test ids and flight hours.
class DetectionTrack {
 public:
  // A new actuator's track: the configured detector, fresh. Throws std::logic_error when `config` is one
  // validate() refuses.
  explicit DetectionTrack(const DetectorConfig& config);

  // The checks of a feature value before any track is looked up or made.
  static std::optional<Refusal> check(double flight_hours, double value, const std::string& feature);

  // After check(): the test id and flight hours must go forward; then the detector's step. Either the status
  // to publish or why the sample is refused (the state is then unchanged).
  struct Step {
    std::optional<AnomalyResult> status;
    std::optional<Refusal> refusal;
  };
  Step on_feature(uint64_t test_id, double flight_hours, double value);

  uint64_t last_test_id() const noexcept { return last_test_id_; }
  double last_flight_hours() const noexcept { return last_flight_hours_; }

  // The state row: the detector's own text is made now (a snapshot), its JSON wrapping when the returned
  // function runs (on the state writer's thread).
  std::function<std::string()> snapshot() const;
  // The track from a state row, or the reason it is refused.
  [[nodiscard]] static Result<DetectionTrack> deserialize(const std::string& text);

 private:
  DetectionTrack() = default;
  std::unique_ptr<Detector> detector_;
  uint64_t last_test_id_ = 0;
  double last_flight_hours_ = 0.0;
  bool observed_ = false;  // a feature has been taken (the ordering applies from the second)
};

}  // namespace phm::anomaly
