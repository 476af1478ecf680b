// window_validation.cpp: the content checks of an untrusted phase-current window.
#include <algorithm>
#include <cmath>
#include <string>

#include "phm/feature/window.hpp"

#include "lanes.hpp"

namespace phm::feature {

std::string_view to_string(RejectionReason reason) {
  switch (reason) {
    case RejectionReason::kEmptyActuatorId: return "empty_actuator_id";
    case RejectionReason::kActuatorIdTooLong: return "actuator_id_too_long";
    case RejectionReason::kActuatorIdNotPrintable: return "actuator_id_not_printable";
    case RejectionReason::kUnknownActuator: return "unknown_actuator";
    case RejectionReason::kBadSampleRate: return "bad_sample_rate";
    case RejectionReason::kBadFlightHours: return "bad_flight_hours";
    case RejectionReason::kPhaseLengthMismatch: return "phase_length_mismatch";
    case RejectionReason::kTooFewSamples: return "too_few_samples";
    case RejectionReason::kTooManySamples: return "too_many_samples";
    case RejectionReason::kVoltageLengthMismatch: return "voltage_length_mismatch";
    case RejectionReason::kTheoreticalCurrentLengthMismatch: return "theoretical_current_length_mismatch";
    case RejectionReason::kNonFiniteSample: return "non_finite_sample";
    case RejectionReason::kRepeatedTestId: return "repeated_test_id";
    case RejectionReason::kOutOfOrderTestId: return "out_of_order_test_id";
    case RejectionReason::kTooManyActuators: return "too_many_actuators";
  }
  return "unknown_reason";
}

namespace {

Rejection reject(RejectionReason reason, std::string message) { return {reason, std::move(message)}; }

// Either all three channels are empty or all have exactly n samples.
bool triple_consistent(std::span<const float> x, std::span<const float> y, std::span<const float> z, std::size_t n) {
  const bool all_empty = x.empty() && y.empty() && z.empty();
  const bool all_n = x.size() == n && y.size() == n && z.size() == n;
  return all_empty || all_n;
}

std::optional<Rejection> first_non_finite(std::span<const float> x, const char* channel) {
  if (lanes::all_finite(x)) return std::nullopt;  // the common case, without a branch per sample
  const auto it = std::find_if(x.begin(), x.end(), [](float v) { return !std::isfinite(v); });
  if (it == x.end()) return std::nullopt;
  return reject(RejectionReason::kNonFiniteSample,
                std::string(channel) + "[" + std::to_string(it - x.begin()) + "] is not finite");
}

}  // namespace

std::optional<Rejection> validate_window(const WindowView& w, const ValidationLimits& limits) {
  if (w.actuator_id.empty()) return reject(RejectionReason::kEmptyActuatorId, "actuator id is empty");
  if (w.actuator_id.size() > limits.max_actuator_id_length) {
    return reject(RejectionReason::kActuatorIdTooLong, "actuator id has " + std::to_string(w.actuator_id.size()) +
                                                           " characters, at most " +
                                                           std::to_string(limits.max_actuator_id_length) + " allowed");
  }
  // Printable ASCII only: the id ends up in logs, file names and database keys.
  if (!std::all_of(w.actuator_id.begin(), w.actuator_id.end(), [](char ch) { return ch > 0x20 && ch < 0x7f; })) {
    return reject(RejectionReason::kActuatorIdNotPrintable,
                  "actuator id contains a space, control or non-ASCII character");
  }
  if (!limits.allowed_actuators.empty() && std::find(limits.allowed_actuators.begin(), limits.allowed_actuators.end(),
                                                     w.actuator_id) == limits.allowed_actuators.end()) {
    return reject(RejectionReason::kUnknownActuator,
                  "actuator '" + std::string(w.actuator_id) + "' is not in the configured list");
  }
  if (!std::isfinite(w.sample_rate_hz) || w.sample_rate_hz <= 0.0) {
    return reject(RejectionReason::kBadSampleRate,
                  "sample rate " + std::to_string(w.sample_rate_hz) + " Hz is not positive and finite");
  }
  if (!std::isfinite(w.flight_hours) || w.flight_hours < 0.0) {
    return reject(RejectionReason::kBadFlightHours,
                  "flight hours " + std::to_string(w.flight_hours) + " is not a finite value >= 0");
  }
  const std::size_t n = w.i_a.size();
  if (w.i_b.size() != n || w.i_c.size() != n) {
    return reject(RejectionReason::kPhaseLengthMismatch, "phase lengths differ: i_a " + std::to_string(n) + ", i_b " +
                                                             std::to_string(w.i_b.size()) + ", i_c " +
                                                             std::to_string(w.i_c.size()));
  }
  if (n < limits.min_samples) {
    return reject(RejectionReason::kTooFewSamples,
                  std::to_string(n) + " samples per phase, at least " + std::to_string(limits.min_samples) + " needed");
  }
  if (n > limits.max_samples) {
    return reject(RejectionReason::kTooManySamples,
                  std::to_string(n) + " samples per phase, at most " + std::to_string(limits.max_samples) + " allowed");
  }
  if (!triple_consistent(w.v_a, w.v_b, w.v_c, n)) {
    return reject(RejectionReason::kVoltageLengthMismatch, "voltages must be all empty or all " + std::to_string(n) +
                                                               " samples: v_a " + std::to_string(w.v_a.size()) +
                                                               ", v_b " + std::to_string(w.v_b.size()) + ", v_c " +
                                                               std::to_string(w.v_c.size()));
  }
  if (!triple_consistent(w.ihat_a, w.ihat_b, w.ihat_c, n)) {
    return reject(RejectionReason::kTheoreticalCurrentLengthMismatch,
                  "theoretical currents must be all empty or all " + std::to_string(n) + " samples: ihat_a " +
                      std::to_string(w.ihat_a.size()) + ", ihat_b " + std::to_string(w.ihat_b.size()) + ", ihat_c " +
                      std::to_string(w.ihat_c.size()));
  }
  const std::pair<std::span<const float>, const char*> channels[] = {{w.i_a, "i_a"},       {w.i_b, "i_b"},
                                                                     {w.i_c, "i_c"},       {w.v_a, "v_a"},
                                                                     {w.v_b, "v_b"},       {w.v_c, "v_c"},
                                                                     {w.ihat_a, "ihat_a"}, {w.ihat_b, "ihat_b"},
                                                                     {w.ihat_c, "ihat_c"}};
  for (const auto& [samples, name] : channels) {
    if (auto r = first_non_finite(samples, name)) return r;
  }
  return std::nullopt;
}

}  // namespace phm::feature
