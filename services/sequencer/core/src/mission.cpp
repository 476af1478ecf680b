// mission.cpp: see mission.hpp.
#include "phm/sequencer/mission.hpp"

#include <nlohmann/json.hpp>

#include <sstream>

namespace phm::sequencer {

double Mission::duration_h() const {
  double t = 0.0;
  for (const Segment& s : flight) t += s.duration_h;
  return t;
}

MissionPlanner::MissionPlanner(uint64_t seed, MissionProfile profile) : profile_(profile), rng_(seed) {
  next_departure_c_ = uniform(profile_.ground_min_c, profile_.ground_max_c);
}

double MissionPlanner::uniform(double lo, double hi) {
  // 53 random bits → [0, 1): the same on every platform for the same engine state.
  const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

Mission MissionPlanner::next() {
  Mission m;
  m.index = count_++;
  m.departure_ground_c = next_departure_c_;
  m.arrival_ground_c = uniform(profile_.ground_min_c, profile_.ground_max_c);
  next_departure_c_ = m.arrival_ground_c;
  const MissionProfile& p = profile_;
  m.flight.push_back(Segment{Phase::kTakeoff, p.takeoff_h + uniform(0.0, p.takeoff_spread_h), m.departure_ground_c,
                             p.cruise_c, p.takeoff_load + uniform(0.0, p.takeoff_load_spread), m.index});
  m.flight.push_back(Segment{Phase::kCruise, p.cruise_h + uniform(0.0, p.cruise_spread_h), p.cruise_c, p.cruise_c,
                             p.cruise_load + uniform(0.0, p.cruise_load_spread), m.index});
  m.flight.push_back(Segment{Phase::kLanding, p.landing_h + uniform(0.0, p.landing_spread_h), p.cruise_c,
                             m.arrival_ground_c, p.landing_load + uniform(0.0, p.landing_load_spread), m.index});
  return m;
}

std::string MissionPlanner::serialize() const {
  std::ostringstream rng;
  rng << rng_;
  nlohmann::json j{{"rng", rng.str()}, {"count", count_}};
  std::ostringstream dep;
  dep.precision(17);
  dep << next_departure_c_;
  j["next_departure_c"] = dep.str();
  return j.dump();
}

MissionPlanner MissionPlanner::deserialize(const std::string& text, MissionProfile profile) {
  const nlohmann::json j = nlohmann::json::parse(text);
  MissionPlanner p(0, profile);
  std::istringstream rng(j.at("rng").get<std::string>());
  rng >> p.rng_;
  if (!rng) throw std::runtime_error("mission planner: corrupt generator state");
  p.count_ = j.at("count").get<uint32_t>();
  p.next_departure_c_ = std::stod(j.at("next_departure_c").get<std::string>());
  return p;
}

}  // namespace phm::sequencer
