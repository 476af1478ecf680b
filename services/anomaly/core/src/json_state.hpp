// json_state.hpp (private): JSON helpers shared by the detectors' serialisers.
#pragma once

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "phm/anomaly/detector.hpp"
#include "phm/anomaly/detector_config.hpp"
#include "phm/anomaly/result.hpp"

#include <cstdint>
#include <string>

namespace phm::anomaly::detail {

// JSON has no NaN: a NaN is written as null and read back as NaN. Finite doubles round-trip exactly
// (nlohmann writes the shortest representation that parses back to the same value).
inline nlohmann::json number_or_null(double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); }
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

// The part of the persisted state every detector shares: format version, kind, configuration, last
// result and the count of samples used. The detectors add their own fields to it.
inline nlohmann::json state_envelope(DetectorKind kind, const DetectorConfig& config, const AnomalyResult& last,
                                     std::uint64_t samples_used) {
  return {{"version", 1},
          {"kind", to_string(kind)},
          {"config", to_json(config)},
          {"last", to_json(last)},
          {"samples_used", samples_used}};
}

// A state document opened by a detector's deserialize(): the parsed JSON, its configuration, last
// result and samples used, once version and kind are checked.
struct OpenedState {
  nlohmann::json doc;
  DetectorConfig config;
  AnomalyResult last;
  std::uint64_t samples_used = 0;
};
inline Result<OpenedState> open_state(const std::string& text, DetectorKind kind) {
  using R = Result<OpenedState>;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return R::failure("detector state is not a JSON object");
  try {
    if (j.at("version").get<int>() != 1) return R::failure("unsupported detector state version");
    const std::string expected(to_string(kind));
    if (j.at("kind").get<std::string>() != expected) return R::failure("state is not of kind \"" + expected + "\"");
    auto config = detector_config_from_json(j.at("config"));
    if (!config) return R::failure("state configuration: " + config.error);
    OpenedState out{std::move(j), std::move(*config.value), {}, 0};
    out.last = result_from_json(out.doc.at("last"));
    out.samples_used = out.doc.at("samples_used").get<std::uint64_t>();
    return R::success(std::move(out));
  } catch (const nlohmann::json::exception& e) {
    return R::failure(std::string("detector state: ") + e.what());
  }
}

}  // namespace phm::anomaly::detail
