// fleet_scenarios_test.cpp: the shipped scenarios (deploy/scenarios, issue 4) and their lives.
//
// Every life is recomputed here from the degradation core (Eq. 4, Eq. 7) with the sequencer's
// mission planner, without the plant: the 20 single-fault data sets must end between 300 and 600
// flight hours and the index must list what the code computes. A second check drives the
// sequencer's check schedule and applies each test's segments as phm-ema-sim does, to show that
// life_of() is the life a run of the fleet ends at.
#include "phm/ema_sim/degradation.hpp"
#include "phm/ema_sim/life.hpp"
#include "phm/ema_sim/scenario.hpp"
#include "phm/sequencer/check_schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace phm::ema_sim {
namespace {

const std::filesystem::path kDir = PHM_SCENARIO_DIR;

struct IndexRow {
  std::string file, kind, degrading_actuator, fault_phase, speed, second_fault, life_h;
  uint64_t seed = 0;
  double hours_limit = 0.0;
};

std::vector<IndexRow> read_index() {
  std::ifstream in(kDir / "index.tsv");
  EXPECT_TRUE(in) << "no index.tsv in " << kDir;
  std::vector<IndexRow> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, '\t');) c.push_back(f);
    EXPECT_EQ(c.size(), 9u) << line;
    if (c.size() != 9u) continue;
    if (header) {
      EXPECT_EQ(c[0], "file");
      EXPECT_EQ(c[7], "life_h");
      header = false;
      continue;
    }
    rows.push_back(IndexRow{c[0], c[1], c[3], c[4], c[5], c[6], c[7], std::stoull(c[2]), std::stod(c[8])});
  }
  return rows;
}

const ActuatorScenario* degrading(const Scenario& s) {
  const ActuatorScenario* d = nullptr;
  for (const ActuatorScenario& a : s.actuators) {
    if (a.fault_phase) {
      EXPECT_EQ(d, nullptr) << s.name << ": one degrading actuator per scenario";
      d = &a;
    }
  }
  return d;
}

TEST(FleetScenarios, TwentyDataSetsLiveBetween300And600FlightHours) {
  const std::vector<IndexRow> rows = read_index();
  const plant::PlantParams params = plant::default_params();
  const DegradationLaw law = default_law();
  std::vector<double> single_lives;
  std::set<std::string> actuators, phases;
  int multi = 0;
  for (const IndexRow& r : rows) {
    SCOPED_TRACE(r.file);
    const auto loaded = load_scenario((kDir / r.file).string());
    ASSERT_TRUE(loaded) << loaded.error;  // the file and line of a bad file
    const Scenario& s = *loaded;
    EXPECT_EQ(s.seed, r.seed);
    EXPECT_EQ(s.surface, "aileron_l");
    ASSERT_EQ(s.actuators.size(), 2u);
    const ActuatorScenario* d = degrading(s);
    if (r.kind == "multi") ++multi;
    if (d == nullptr) {  // a second fault alone: no end of life, run for hours_limit
      EXPECT_EQ(r.kind, "multi");
      EXPECT_EQ(r.life_h, "-");
      EXPECT_GT(r.hours_limit, 0.0);
      continue;
    }
    EXPECT_EQ(d->id, r.degrading_actuator);
    EXPECT_EQ(std::string(1, static_cast<char>('a' + *d->fault_phase)), r.fault_phase);
    EXPECT_NEAR(d->degradation_speed, std::stod(r.speed), 5e-4);
    EXPECT_DOUBLE_EQ(d->initial_fault_ratio, 1e-4);  // W_f,0 of Eq. 7
    const LifeResult life = life_of(*d, s.seed, law, params);
    ASSERT_TRUE(life.life_h.has_value()) << "no end of life within 5000 h";
    EXPECT_NEAR(*life.life_h, std::stod(r.life_h), 0.01) << "index.tsv is stale: run tools/generate_fleet.py";
    EXPECT_EQ(r.hours_limit, 0.0);
    EXPECT_GE(*life.life_h, 300.0);
    EXPECT_LE(*life.life_h, 600.0);
    EXPECT_GE(life.final_fault_ratio, 0.6);
    if (r.kind == "single") {
      single_lives.push_back(*life.life_h);
      actuators.insert(d->id);
      phases.insert(r.fault_phase);
      EXPECT_EQ(r.second_fault, "none");
      EXPECT_DOUBLE_EQ(d->magnet_health, 1.0);
      EXPECT_DOUBLE_EQ(d->efficiency_factor, 1.0);
    }
  }
  ASSERT_EQ(single_lives.size(), 20u) << "the paper's 20 data sets";
  EXPECT_GE(multi, 3) << "the §7 multi-fault cases";
  EXPECT_EQ(actuators.size(), 2u);
  EXPECT_EQ(phases.size(), 3u);
  // Spread over the range, not clustered: the shortest near 300 h, the longest near 600 h.
  std::sort(single_lives.begin(), single_lives.end());
  std::cout << "lives of the 20 data sets: " << single_lives.front() << " .. " << single_lives.back() << " h\n";
  EXPECT_LT(single_lives.front(), 340.0);
  EXPECT_GT(single_lives.back(), 560.0);
}

TEST(FleetScenarios, MissionRandomnessAloneSpreadsTheLives) {
  // The same speed on the 20 data sets' seeds: the lives differ by the missions' temperatures only.
  ActuatorScenario a;
  a.id = "ema_l1";
  a.fault_phase = 0;
  std::vector<double> logs;
  for (uint64_t seed = 101; seed <= 120; ++seed) {
    const LifeResult r = life_of(a, seed, default_law(), plant::default_params());
    ASSERT_TRUE(r.life_h.has_value());
    logs.push_back(std::log(*r.life_h));
  }
  double mean = 0.0, var = 0.0;
  for (double x : logs) mean += x / logs.size();
  for (double x : logs) var += (x - mean) * (x - mean) / logs.size();
  const double sd = std::sqrt(var);
  std::cout << "speed 1: geometric-mean life " << std::exp(mean) << " h, sd of ln(life) " << sd << "\n";
  EXPECT_GT(sd, 0.03);
  EXPECT_LT(sd, 0.15);
  // β of default_law() puts speed 1 in the middle of the range (docs/services/ema-sim.md).
  EXPECT_GT(std::exp(mean), 380.0);
  EXPECT_LT(std::exp(mean), 480.0);
}

TEST(FleetScenarios, LifeIsWhereTheSequencerEndsTheRun) {
  // The sequencer's check schedule commands the tests, each simulator ages by the segments its
  // test carries (apply_missions, as phm-ema-sim's on_command), and the run ends at the first
  // test whose truth has W_f >= 0.6: the same flight hours as life_of().
  const auto loaded = load_scenario((kDir / "demo.scn").string());
  ASSERT_TRUE(loaded) << loaded.error;
  const Scenario& s = *loaded;
  const ActuatorScenario& mon = *degrading(s);
  const plant::PlantParams params = plant::default_params();
  sequencer::ScheduleConfig sc;
  sc.seed = s.seed;
  sequencer::CheckSchedule schedule(sc);
  ActuatorHealth health = ActuatorHealth::initial(mon);
  uint64_t tests = 0;
  double end_h = -1.0;
  while (end_h < 0.0 && schedule.flight_hours() < 2000.0) {
    if (schedule.between_checks()) schedule.fly();
    const auto t = schedule.next_test();
    ASSERT_TRUE(t.has_value());
    std::vector<SegmentInput> segs;
    for (const sequencer::Segment& g : t->segments) {
      segs.push_back(SegmentInput{g.duration_h, g.ambient_start_c, g.ambient_end_c, g.load_fraction, g.mission});
    }
    apply_missions(health, mon, default_law(), params, segs);
    ++tests;
    ASSERT_TRUE(schedule.complete(t->test_id, false));
    if (health.health.fault_ratio[static_cast<std::size_t>(*mon.fault_phase)] >= 0.6) end_h = t->flight_hours;
  }
  const LifeResult life = life_of(mon, s.seed, default_law(), params);
  ASSERT_TRUE(life.life_h.has_value());
  EXPECT_DOUBLE_EQ(end_h, *life.life_h);
  std::cout << "demo: end of life at " << end_h << " flight hours, test " << tests << "\n";
  EXPECT_GT(tests, 900u);  // about 1100 tests: the demo's whole life (tools/demo.sh)
  EXPECT_LT(tests, 1300u);
}

}  // namespace
}  // namespace phm::ema_sim
