// test_id_tracker.hpp: remembers the last accepted test id per actuator, so that a repeated or out-of-
// order window (a DDS re-delivery, a replay, a restarted publisher) is rejected and never counted twice.
// phm-feature stores it as one row per actuator (encode_test_id / decode_test_id), so that a batch
// writes only the actuators it touched; the single JSON document (to_json / from_json) was the stored
// form before, and is still read once, to move an older state directory to rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "phm/feature/result.hpp"
#include "phm/feature/window.hpp"

namespace phm::feature {

class TestIdTracker {
 public:
  explicit TestIdTracker(std::size_t max_actuators = 1024) : max_actuators_(max_actuators) {}

  // Would a window with this id be accepted? Test ids must strictly increase per actuator.
  std::optional<Rejection> check(std::string_view actuator_id, std::uint64_t test_id) const;
  // Records test_id as the last accepted one. Precondition: check() returned nothing.
  void accept(std::string_view actuator_id, std::uint64_t test_id);
  // check() and, when it passes, accept().
  std::optional<Rejection> check_and_accept(std::string_view actuator_id, std::uint64_t test_id);

  std::optional<std::uint64_t> last_test_id(std::string_view actuator_id) const;
  std::size_t size() const { return last_.size(); }
  std::size_t max_actuators() const { return max_actuators_; }
  const std::map<std::string, std::uint64_t, std::less<>>& entries() const { return last_; }

  // Sets an actuator's last test id from the stored state, without the max_actuators bound: a state
  // built under a higher bound is kept whole (no test id forgotten); the bound then applies to new
  // actuators only (check() rejects a new one while size() >= max_actuators()).
  void restore(std::string_view actuator_id, std::uint64_t test_id);

  // {"version":1,"max_actuators":N,"last_test_id":{"<actuator>":<uint64>,...}}
  std::string to_json() const;
  static Result<TestIdTracker> from_json(std::string_view json);

  bool operator==(const TestIdTracker&) const = default;

 private:
  std::size_t max_actuators_;
  std::map<std::string, std::uint64_t, std::less<>> last_;
};

// A stored test id: its decimal digits. decode_test_id() accepts exactly that (no sign, space or other
// character, no value above 2^64 - 1) and returns nothing otherwise.
std::string encode_test_id(std::uint64_t test_id);
std::optional<std::uint64_t> decode_test_id(std::string_view text);

// validate_window(), then the test-id check; the id is recorded only when the whole window is accepted,
// so a malformed window does not use up its test id.
std::optional<Rejection> validate_and_track(const WindowView& window, const ValidationLimits& limits,
                                            TestIdTracker& tracker);

}  // namespace phm::feature
