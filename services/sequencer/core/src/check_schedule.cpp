// check_schedule.cpp: see check_schedule.hpp.
#include "phm/sequencer/check_schedule.hpp"

#include <nlohmann/json.hpp>

#include <sstream>
#include <stdexcept>

namespace phm::sequencer {

CheckSchedule::CheckSchedule(ScheduleConfig config)
    : config_(std::move(config)),
      planner_(config_.seed),
      mission_(planner_.next()),
      next_test_id_(config_.first_test_id) {}

uint64_t CheckSchedule::derive_seed(uint64_t test_id) const {
  // splitmix64 of (seed, test id): independent, reproducible variations per test.
  uint64_t z = config_.seed * 0x9E3779B97F4A7C15ULL + test_id;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::optional<PlannedTest> CheckSchedule::next_test() {
  if (outstanding_) return std::nullopt;
  if (step_ >= 2) return std::nullopt;  // fly() first
  PlannedTest t;
  t.test_id = next_test_id_++;
  t.kind = check_;
  const bool a_monitored = (step_ == 0);
  t.monitored = a_monitored ? config_.actuator_a : config_.actuator_b;
  t.opposing = a_monitored ? config_.actuator_b : config_.actuator_a;
  t.flight_hours = flight_hours_;
  t.ambient_c = check_ == CheckKind::kPreFlight ? mission_.departure_ground_c : mission_.arrival_ground_c;
  t.seed = derive_seed(t.test_id);
  t.mission = mission_.index;
  t.segments = std::move(pending_segments_);
  pending_segments_.clear();
  outstanding_ = t.test_id;
  outstanding_test_ = t;
  return t;
}

bool CheckSchedule::complete(uint64_t test_id, bool aborted) {
  if (!outstanding_ || *outstanding_ != test_id) return false;
  if (aborted) {
    ++aborted_;
    // The segments the test carried are flown whatever the test's outcome: keep them for the next.
    if (outstanding_test_) {
      pending_segments_.insert(pending_segments_.begin(), outstanding_test_->segments.begin(),
                               outstanding_test_->segments.end());
    }
  }
  outstanding_.reset();
  outstanding_test_.reset();
  ++step_;
  return true;
}

bool CheckSchedule::between_checks() const { return !outstanding_ && step_ >= 2; }

std::optional<double> CheckSchedule::advance(double max_hours) {
  if (!between_checks()) return 0.0;
  if (max_hours > 0.0 && check_ == CheckKind::kPostFlight && flight_hours_ >= max_hours) return std::nullopt;
  return fly();
}

double CheckSchedule::fly() {
  if (!between_checks()) throw std::logic_error("fly() with a check in progress");
  step_ = 0;
  if (check_ == CheckKind::kPreFlight) {
    check_ = CheckKind::kPostFlight;
    const double h = mission_.duration_h();
    flight_hours_ += h;
    pending_segments_.insert(pending_segments_.end(), mission_.flight.begin(), mission_.flight.end());
    return h;
  }
  check_ = CheckKind::kPreFlight;
  mission_ = planner_.next();
  return 0.0;
}

namespace {
std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
nlohmann::json segment_json(const Segment& s) {
  return {{"phase", static_cast<int>(s.phase)},  {"duration_h", exact(s.duration_h)},
          {"start_c", exact(s.ambient_start_c)}, {"end_c", exact(s.ambient_end_c)},
          {"load", exact(s.load_fraction)},      {"mission", s.mission}};
}
Segment segment_from(const nlohmann::json& j) {
  return Segment{static_cast<Phase>(j.at("phase").get<int>()),  std::stod(j.at("duration_h").get<std::string>()),
                 std::stod(j.at("start_c").get<std::string>()), std::stod(j.at("end_c").get<std::string>()),
                 std::stod(j.at("load").get<std::string>()),    j.at("mission").get<uint32_t>()};
}
}  // namespace

std::string CheckSchedule::serialize() const {
  nlohmann::json j;
  j["planner"] = planner_.serialize();
  j["mission"] = {{"index", mission_.index},
                  {"departure_c", exact(mission_.departure_ground_c)},
                  {"arrival_c", exact(mission_.arrival_ground_c)},
                  {"flight", nlohmann::json::array()}};
  for (const Segment& s : mission_.flight) j["mission"]["flight"].push_back(segment_json(s));
  j["check"] = static_cast<int>(check_);
  j["step"] = step_;
  j["next_test_id"] = next_test_id_;
  // An outstanding test at a restart is lost with the process: it counts as aborted on restore.
  j["outstanding"] = outstanding_ ? nlohmann::json(*outstanding_) : nlohmann::json(nullptr);
  j["flight_hours"] = exact(flight_hours_);
  j["aborted"] = aborted_;
  j["pending"] = nlohmann::json::array();
  // Segments of a test still in flight are not known to have reached the simulators: keep them.
  std::vector<Segment> pending = pending_segments_;
  if (outstanding_test_)
    pending.insert(pending.begin(), outstanding_test_->segments.begin(), outstanding_test_->segments.end());
  for (const Segment& s : pending) j["pending"].push_back(segment_json(s));
  return j.dump();
}

CheckSchedule CheckSchedule::deserialize(const std::string& text, ScheduleConfig config) {
  const nlohmann::json j = nlohmann::json::parse(text);
  CheckSchedule c(std::move(config));
  c.planner_ = MissionPlanner::deserialize(j.at("planner").get<std::string>());
  c.mission_.index = j.at("mission").at("index").get<uint32_t>();
  c.mission_.departure_ground_c = std::stod(j.at("mission").at("departure_c").get<std::string>());
  c.mission_.arrival_ground_c = std::stod(j.at("mission").at("arrival_c").get<std::string>());
  c.mission_.flight.clear();
  for (const auto& s : j.at("mission").at("flight")) c.mission_.flight.push_back(segment_from(s));
  c.check_ = static_cast<CheckKind>(j.at("check").get<int>());
  c.step_ = j.at("step").get<int>();
  c.next_test_id_ = j.at("next_test_id").get<uint64_t>();
  c.flight_hours_ = std::stod(j.at("flight_hours").get<std::string>());
  c.aborted_ = j.at("aborted").get<uint64_t>();
  for (const auto& s : j.at("pending")) c.pending_segments_.push_back(segment_from(s));
  if (!j.at("outstanding").is_null()) {  // the test in flight when the process stopped
    ++c.aborted_;
    ++c.step_;
  }
  return c;
}

}  // namespace phm::sequencer
