// mission.hpp: the regional-transport mission profile of §5.1, drawn from a seeded generator.
//
// A mission is ground (pre-flight) → take-off → cruise → landing → ground (post-flight). Each phase's
// duration and mean actuator load is a constant plus a random part (weather, delays); the mean
// mission lasts 1.5 h. The ground temperature at departure and at arrival is uniform in
// [−40, 40] °C; the ambient varies linearly from the ground value to −54 °C over take-off, stays at
// −54 °C in cruise and returns linearly to the arrival ground value over landing (§5.1). The
// generator is std::mt19937_64 with explicit, portable draws (no std::*_distribution, whose
// output differs between standard libraries), so a seed gives the same missions everywhere.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace phm::sequencer {

enum class Phase { kGround, kTakeoff, kCruise, kLanding };

struct Segment {
  Phase phase = Phase::kGround;
  double duration_h = 0.0;
  double ambient_start_c = 0.0;
  double ambient_end_c = 0.0;
  double load_fraction = 0.0;  // mean actuator load, fraction of the maximum
  uint32_t mission = 0;
};

struct Mission {
  uint32_t index = 0;
  double departure_ground_c = 0.0;
  double arrival_ground_c = 0.0;
  std::vector<Segment> flight;  // take-off, cruise, landing
  double duration_h() const;
};

// Constants of the profile; the random parts are uniform in [0, spread].
struct MissionProfile {
  double takeoff_h = 0.10, takeoff_spread_h = 0.05;
  double landing_h = 0.15, landing_spread_h = 0.05;
  double cruise_h = 1.10, cruise_spread_h = 0.20;  // mean mission: 0.125 + 1.20 + 0.175 = 1.5 h
  double takeoff_load = 0.35, takeoff_load_spread = 0.20;
  double cruise_load = 0.10, cruise_load_spread = 0.10;
  double landing_load = 0.30, landing_load_spread = 0.20;
  double ground_min_c = -40.0, ground_max_c = 40.0;
  double cruise_c = -54.0;
};

class MissionPlanner {
 public:
  MissionPlanner(uint64_t seed, MissionProfile profile = {});
  Mission next();
  uint32_t missions_planned() const { return count_; }
  // The generator state and the arrival temperature of the last mission (the next departure).
  std::string serialize() const;
  static MissionPlanner deserialize(const std::string& text, MissionProfile profile = {});

 private:
  double uniform(double lo, double hi);
  MissionProfile profile_;
  std::mt19937_64 rng_;
  uint32_t count_ = 0;
  double next_departure_c_;
};

}  // namespace phm::sequencer
