// The §4.1 variations are drawn at full strength and reproducibly.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "phm/plant_sim/test_plan.hpp"

namespace phm::plant {
namespace {

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(PairTestPlan, VariationsHaveThePapersDistributions) {
  const PlantParams p = default_params();
  std::vector<double> amb, load, tload, fric, motor;
  for (std::uint64_t seed = 1; seed <= 4000; ++seed) {
    TestOptions o;
    o.seed = seed;
    const PairTestPlan plan = make_pair_test_plan(p, HealthState{}, HealthState{}, o);
    amb.push_back(plan.ambient_temp_c);
    load.push_back(plan.load.force_n);
    tload.push_back(plan.load.time_s);
    for (const ActuatorTestSpec& s : plan.spec) {
      fric.push_back(s.actual.screw.viscous_friction_nms / p.screw.viscous_friction_nms);
      motor.push_back(s.actual.motor.phase_resistance_ohm / p.motor.phase_resistance_ohm);
    }
  }
  EXPECT_GE(*std::min_element(amb.begin(), amb.end()), -40.0);
  EXPECT_LE(*std::max_element(amb.begin(), amb.end()), 40.0);
  EXPECT_NEAR(stddev(amb), 80.0 / std::sqrt(12.0), 1.0);
  EXPECT_NEAR(mean(load), 0.0, 100.0);
  EXPECT_NEAR(stddev(load), 0.2 * p.surface.max_aero_load_n, 0.05 * 0.2 * p.surface.max_aero_load_n);
  EXPECT_NEAR(mean(tload), 0.5 * p.test.duration_s, 0.02);
  EXPECT_NEAR(stddev(fric), 0.40, 0.03);  // truncation at > 0 only (0.6 % of draws)
  EXPECT_NEAR(mean(fric), 1.0, 0.03);
  EXPECT_NEAR(stddev(motor), 0.01, 0.001);
}

TEST(PairTestPlan, SameSeedSamePlanAndActuatorsDrawIndependently) {
  const PlantParams p = default_params();
  TestOptions o;
  o.seed = 42;
  const PairTestPlan a = make_pair_test_plan(p, HealthState{}, HealthState{}, o);
  const PairTestPlan b = make_pair_test_plan(p, HealthState{}, HealthState{}, o);
  EXPECT_EQ(a.ambient_temp_c, b.ambient_temp_c);
  EXPECT_EQ(a.load.force_n, b.load.force_n);
  EXPECT_TRUE(same_values(a.spec[1].actual, b.spec[1].actual));
  EXPECT_EQ(a.spec[0].noise_seed, b.spec[0].noise_seed);
  EXPECT_FALSE(same_values(a.spec[0].actual, a.spec[1].actual));
  EXPECT_NE(a.spec[0].noise_seed, a.spec[1].noise_seed);
}

TEST(PairTestPlan, AmbientOverrideDoesNotShiftTheOtherDraws) {
  const PlantParams p = default_params();
  TestOptions o;
  o.seed = 9;
  const PairTestPlan a = make_pair_test_plan(p, HealthState{}, HealthState{}, o);
  o.ambient_temp_c = 25.0;
  const PairTestPlan b = make_pair_test_plan(p, HealthState{}, HealthState{}, o);
  EXPECT_EQ(b.ambient_temp_c, 25.0);
  EXPECT_EQ(a.load.force_n, b.load.force_n);
  EXPECT_TRUE(same_values(a.spec[0].actual, b.spec[0].actual));
}

}  // namespace
}  // namespace phm::plant
