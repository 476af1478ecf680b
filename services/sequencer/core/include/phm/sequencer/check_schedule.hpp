// check_schedule.hpp: what the flight-control computer commands, and when (§4, §5.1).
//
// Every mission has a pre-flight and a post-flight check; each check is two tests with the roles
// inverted, so every actuator of the surface is monitored twice per mission. The schedule is a
// pure state machine: next_test() gives the test to command when none is outstanding, the node
// reports each test's outcome with complete(), and fly() advances the aircraft through the mission
// between the two checks. An aborted test (partner missing, timeout) is recorded and the schedule
// moves on: the actuator is tested again at the next check. The state serialises to JSON so a
// restarted sequencer continues with the same test ids, missions and flight hours.
#pragma once

#include "phm/sequencer/mission.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace phm::sequencer {

enum class CheckKind { kPreFlight, kPostFlight };

struct ScheduleConfig {
  std::string surface_id = "aileron_l";
  std::string actuator_a = "ema_l1";
  std::string actuator_b = "ema_l2";
  uint64_t seed = 1;
  uint64_t first_test_id = 1;
};

struct PlannedTest {
  uint64_t test_id = 0;
  CheckKind kind = CheckKind::kPreFlight;
  std::string monitored, opposing;
  double flight_hours = 0.0;
  double ambient_c = 0.0;
  uint64_t seed = 0;  // seeds the test's §4.1 variations
  uint32_t mission = 0;
  std::vector<Segment> segments;  // flown since the previous check
};

class CheckSchedule {
 public:
  explicit CheckSchedule(ScheduleConfig config);

  // The next test to command; nullopt while a test is outstanding.
  std::optional<PlannedTest> next_test();
  // The outstanding test ended (aborted or not); false if test_id is not the outstanding one.
  bool complete(uint64_t test_id, bool aborted);
  // True when both tests of the current check are done and the mission (or the next one) must be
  // flown before the next check.
  bool between_checks() const;
  // Flies the mission between the pre- and post-flight checks, or starts the next mission after a
  // post-flight check. Returns the flight hours flown (0 for the ground turnaround).
  double fly();
  // The sequencer's rule between two tests (phm-sequencer and phm-eval): between checks, the run ends
  // after a post-flight check once `max_hours` (> 0) are flown, so that every mission flown is checked
  // (nullopt); otherwise the next leg is flown (its flight hours). Not between checks: 0, nothing flown.
  std::optional<double> advance(double max_hours);

  CheckKind current_check() const { return check_; }
  double flight_hours() const { return flight_hours_; }
  uint64_t tests_commanded() const { return next_test_id_ - config_.first_test_id; }
  uint64_t tests_aborted() const { return aborted_; }
  const Mission& mission() const { return mission_; }
  std::optional<uint64_t> outstanding() const { return outstanding_; }

  std::string serialize() const;
  static CheckSchedule deserialize(const std::string& text, ScheduleConfig config);

 private:
  uint64_t derive_seed(uint64_t test_id) const;
  ScheduleConfig config_;
  MissionPlanner planner_;
  Mission mission_;
  CheckKind check_ = CheckKind::kPreFlight;
  int step_ = 0;  // tests of the current check done: 0, 1, 2
  uint64_t next_test_id_;
  std::optional<uint64_t> outstanding_;
  std::optional<PlannedTest> outstanding_test_;
  double flight_hours_ = 0.0;
  uint64_t aborted_ = 0;
  std::vector<Segment> pending_segments_;
};

}  // namespace phm::sequencer
