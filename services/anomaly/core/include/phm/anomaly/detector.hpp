// detector.hpp: the interface every anomaly detector implements (paper §5), and its result.
//
// A detector turns a stream of one feature of one actuator into a detection confidence. Its whole state,
// including any random-number generator, serialises to JSON so a restarted service continues
// bit-identically (the same inputs give the same outputs as an uninterrupted run).
#pragma once

#include <limits>
#include <string>

#include "phm/anomaly/detector_config.hpp"

namespace phm::anomaly {

struct AnomalyResult {
  double confidence = 0.0;  // [0, 1]; 0 while the baseline or the first window is being built
  bool detected = false;    // latched: once a fault is declared it stays declared (prognosis takes over)
  double detection_flight_hours = std::numeric_limits<double>::quiet_NaN();  // at first detection
  bool baseline_ready = false;
  bool sample_used = false;  // false when the feature was not finite and was ignored

  bool operator==(const AnomalyResult& o) const {
    const bool both_nan = detection_flight_hours != detection_flight_hours &&
                          o.detection_flight_hours != o.detection_flight_hours;
    return confidence == o.confidence && detected == o.detected &&
           (both_nan || detection_flight_hours == o.detection_flight_hours) && baseline_ready == o.baseline_ready &&
           sample_used == o.sample_used;
  }
};

class Detector {
 public:
  virtual ~Detector() = default;
  // One feature value of one monitored window. A non-finite value is ignored (sample_used = false) and
  // leaves the state unchanged.
  virtual AnomalyResult observe(double feature, double flight_hours) = 0;
  virtual AnomalyResult last_result() const = 0;
  virtual const DetectorConfig& config() const = 0;
  DetectorKind kind() const { return config().kind; }
  // The complete state as JSON; deserialize_detector() (detector_factory.hpp) restores it exactly.
  virtual std::string serialize() const = 0;
};

}  // namespace phm::anomaly
