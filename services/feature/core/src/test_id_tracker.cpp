// test_id_tracker.cpp: strictly increasing test ids per actuator, with a JSON state.
#include "phm/feature/test_id_tracker.hpp"

#include <cassert>
#include <charconv>
#include <nlohmann/json.hpp>

namespace phm::feature {

std::optional<Rejection> TestIdTracker::check(std::string_view actuator_id, std::uint64_t test_id) const {
  const auto it = last_.find(actuator_id);
  if (it == last_.end()) {
    if (last_.size() >= max_actuators_) {
      return Rejection{RejectionReason::kTooManyActuators,
                       "already tracking " + std::to_string(last_.size()) + " actuators, the limit"};
    }
    return std::nullopt;
  }
  if (test_id == it->second) {
    return Rejection{RejectionReason::kRepeatedTestId, "test id " + std::to_string(test_id) + " of '" +
                                                           std::string(actuator_id) + "' was already processed"};
  }
  if (test_id < it->second) {
    return Rejection{RejectionReason::kOutOfOrderTestId,
                     "test id " + std::to_string(test_id) + " of '" + std::string(actuator_id) +
                         "' is older than the last accepted " + std::to_string(it->second)};
  }
  return std::nullopt;
}

void TestIdTracker::accept(std::string_view actuator_id, std::uint64_t test_id) {
  assert(!check(actuator_id, test_id).has_value());
  const auto it = last_.find(actuator_id);
  if (it == last_.end()) {
    last_.emplace(std::string(actuator_id), test_id);
  } else {
    it->second = test_id;
  }
}

std::optional<Rejection> TestIdTracker::check_and_accept(std::string_view actuator_id, std::uint64_t test_id) {
  if (auto r = check(actuator_id, test_id)) return r;
  accept(actuator_id, test_id);
  return std::nullopt;
}

void TestIdTracker::restore(std::string_view actuator_id, std::uint64_t test_id) {
  last_.insert_or_assign(std::string(actuator_id), test_id);
}

std::string encode_test_id(std::uint64_t test_id) { return std::to_string(test_id); }

std::optional<std::uint64_t> decode_test_id(std::string_view text) {
  if (text.empty() || text.front() < '0' || text.front() > '9') return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<std::uint64_t> TestIdTracker::last_test_id(std::string_view actuator_id) const {
  const auto it = last_.find(actuator_id);
  if (it == last_.end()) return std::nullopt;
  return it->second;
}

std::string TestIdTracker::to_json() const {
  nlohmann::json ids = nlohmann::json::object();
  for (const auto& [id, test] : last_) ids[id] = test;
  const nlohmann::json j = {{"version", 1}, {"max_actuators", max_actuators_}, {"last_test_id", ids}};
  return j.dump();
}

Result<TestIdTracker> TestIdTracker::from_json(std::string_view json) {
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Result<TestIdTracker>::failure("test id state is not valid JSON");
  if (!j.is_object() || !j.contains("version") || j["version"] != 1) {
    return Result<TestIdTracker>::failure("test id state: missing or unsupported version");
  }
  if (!j.contains("max_actuators") || !j["max_actuators"].is_number_unsigned()) {
    return Result<TestIdTracker>::failure("test id state: max_actuators is not an unsigned integer");
  }
  if (!j.contains("last_test_id") || !j["last_test_id"].is_object()) {
    return Result<TestIdTracker>::failure("test id state: last_test_id is not an object");
  }
  TestIdTracker tracker(j["max_actuators"].get<std::size_t>());
  for (const auto& [id, test] : j["last_test_id"].items()) {
    if (!test.is_number_unsigned()) {
      return Result<TestIdTracker>::failure("test id state: id of '" + id + "' is not unsigned");
    }
    tracker.last_.emplace(id, test.get<std::uint64_t>());
  }
  if (tracker.last_.size() > tracker.max_actuators_) {
    return Result<TestIdTracker>::failure("test id state: more actuators than max_actuators");
  }
  return Result<TestIdTracker>::success(std::move(tracker));
}

std::optional<Rejection> validate_and_track(const WindowView& window, const ValidationLimits& limits,
                                            TestIdTracker& tracker) {
  if (auto r = validate_window(window, limits)) return r;
  return tracker.check_and_accept(window.actuator_id, window.test_id);
}

}  // namespace phm::feature
