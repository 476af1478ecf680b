// json_state.hpp (private): JSON helpers shared by the detectors' serialisers.
#pragma once

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "phm/anomaly/detector.hpp"

namespace phm::anomaly::detail {

// JSON has no NaN: a NaN is written as null and read back as NaN. Finite doubles round-trip exactly
// (nlohmann writes the shortest representation that parses back to the same value).
inline nlohmann::json number_or_null(double x) {
  return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x);
}
inline double number_or_nan(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

inline nlohmann::json to_json(const AnomalyResult& r) {
  return {{"confidence", r.confidence},
          {"detected", r.detected},
          {"detection_flight_hours", number_or_null(r.detection_flight_hours)},
          {"baseline_ready", r.baseline_ready},
          {"sample_used", r.sample_used}};
}
// Throws nlohmann::json::exception on a malformed document; the callers catch it.
inline AnomalyResult result_from_json(const nlohmann::json& j) {
  AnomalyResult r;
  r.confidence = j.at("confidence").get<double>();
  r.detected = j.at("detected").get<bool>();
  r.detection_flight_hours = number_or_nan(j.at("detection_flight_hours"));
  r.baseline_ready = j.at("baseline_ready").get<bool>();
  r.sample_used = j.at("sample_used").get<bool>();
  return r;
}

inline bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace phm::anomaly::detail
