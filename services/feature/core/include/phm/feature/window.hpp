// window.hpp: one acquisition window of phase currents (paper §4: the last 0.5 s of the 1 s pre-/post-
// flight test) as a non-owning view, and its validation. Input comes from the bus and is untrusted:
// validate_window() returns the first reason for rejecting it, or nothing when the window is usable.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace phm::feature {

// Filled by the service from a phm::PhaseCurrentWindow sample; the spans alias the sample's sequences.
struct WindowView {
  std::string_view actuator_id;
  std::uint64_t test_id = 0;
  double flight_hours = 0.0;
  double sample_rate_hz = 0.0;
  std::span<const float> i_a, i_b, i_c;           // phase currents, A
  std::span<const float> v_a, v_b, v_c;           // phase voltages, V; all empty when not fitted (§7)
  std::span<const float> ihat_a, ihat_b, ihat_c;  // theoretical currents (Eq. 28), A; all empty or all n

  // The nine channels, i_a .. ihat_c, in the IDL's order.
  std::array<std::span<const float>*, 9> channels() {
    return {&i_a, &i_b, &i_c, &v_a, &v_b, &v_c, &ihat_a, &ihat_b, &ihat_c};
  }
  std::array<std::span<const float>, 9> channels() const {
    return {i_a, i_b, i_c, v_a, v_b, v_c, ihat_a, ihat_b, ihat_c};
  }

  std::size_t sample_count() const { return i_a.size(); }
  bool has_voltages() const { return !v_a.empty() || !v_b.empty() || !v_c.empty(); }
  bool has_theoretical_currents() const { return !ihat_a.empty() || !ihat_b.empty() || !ihat_c.empty(); }
};

// The view of any window-like object with sample_rate_hz and the nine channels i_a .. ihat_c as
// contiguous float ranges (plant_sim's AcquisitionWindow, a decoded bus sample, ...).
template <class Window>
WindowView make_view(const Window& w, std::string_view actuator_id, std::uint64_t test_id = 1,
                     double flight_hours = 0.0) {
  WindowView v;
  v.actuator_id = actuator_id;
  v.test_id = test_id;
  v.flight_hours = flight_hours;
  v.sample_rate_hz = w.sample_rate_hz;
  v.i_a = w.i_a;
  v.i_b = w.i_b;
  v.i_c = w.i_c;
  v.v_a = w.v_a;
  v.v_b = w.v_b;
  v.v_c = w.v_c;
  v.ihat_a = w.ihat_a;
  v.ihat_b = w.ihat_b;
  v.ihat_c = w.ihat_c;
  return v;
}

struct ValidationLimits {
  std::size_t min_samples = 16;                    // per phase; below this RMS and phasors are meaningless
  std::size_t max_samples = std::size_t{1} << 20;  // per phase; bounds CPU and memory per window
  std::size_t max_actuator_id_length = 63;         // phm.idl string<kMaxIdLength = 64>
  std::vector<std::string> allowed_actuators;      // empty: any printable id within the length bound
  std::size_t max_tracked_actuators = 1024;        // TestIdTracker memory bound
};

enum class RejectionReason {
  kEmptyActuatorId,
  kActuatorIdTooLong,
  kActuatorIdNotPrintable,
  kUnknownActuator,
  kBadSampleRate,        // non-positive or non-finite
  kBadFlightHours,       // negative or non-finite
  kPhaseLengthMismatch,  // i_a, i_b, i_c differ in length
  kTooFewSamples,
  kTooManySamples,
  kVoltageLengthMismatch,             // voltages present but not all of the current length
  kTheoreticalCurrentLengthMismatch,  // î present but not all of the current length
  kNonFiniteSample,                   // NaN or infinity in any present channel
  kRepeatedTestId,
  kOutOfOrderTestId,
  kTooManyActuators,  // the tracker is full (only reachable with an empty allow-list)
};
inline constexpr std::size_t kRejectionReasonCount = 15;

// Stable snake_case name, for counters and logs ("non_finite_sample", ...).
std::string_view to_string(RejectionReason reason);

struct Rejection {
  RejectionReason reason;
  std::string message;  // human-readable detail: which channel, which index, which bound
};

// Content checks of one window, in a fixed order (id, rate, flight hours, lengths, bounds, finiteness).
// Does not look at the test id sequence; see TestIdTracker.
std::optional<Rejection> validate_window(const WindowView& window, const ValidationLimits& limits);

}  // namespace phm::feature
