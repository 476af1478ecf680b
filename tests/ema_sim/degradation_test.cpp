// degradation_test.cpp: Eq. 7 between tests, driven by the Eq. 4 winding temperature.
#include "phm/ema_sim/degradation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace phm::ema_sim {
namespace {

ActuatorScenario degrading(double speed = 1.0) {
  ActuatorScenario s;
  s.id = "a";
  s.fault_phase = 0;
  s.degradation_speed = speed;
  return s;
}

SegmentInput segment(double hours, double ambient, uint32_t mission, double load = 0.1) {
  return SegmentInput{hours, ambient, ambient, load, mission};
}

TEST(Degradation, FollowsEq7AtTheWindingTemperature) {
  const plant::PlantParams p = plant::default_params();
  const DegradationLaw law = default_law();
  const ActuatorScenario sc = degrading();
  ActuatorHealth h = ActuatorHealth::initial(sc);
  EXPECT_DOUBLE_EQ(h.health.fault_ratio[0], 1e-4);
  h.winding_temp_c = 0.0;
  apply_segment(h, sc, law, p, SegmentInput{0.5, 0.0, 0.0, 0.0, 0});  // no load: T_w stays at ambient
  const double gamma = law.beta_per_h * std::exp(law.alpha_per_c * 0.0);
  EXPECT_NEAR(h.health.fault_ratio[0], 1e-4 * std::exp(gamma * 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(h.health.fault_ratio[1], 0.0);
  EXPECT_DOUBLE_EQ(h.operated_h, 0.5);
}

TEST(Degradation, HotterWindingsAgeFaster) {
  const plant::PlantParams p = plant::default_params();
  const ActuatorScenario sc = degrading();
  ActuatorHealth cold = ActuatorHealth::initial(sc), hot = ActuatorHealth::initial(sc);
  cold.winding_temp_c = -40.0;
  hot.winding_temp_c = 40.0;
  apply_segment(cold, sc, default_law(), p, segment(1.0, -40.0, 0));
  apply_segment(hot, sc, default_law(), p, segment(1.0, 40.0, 0));
  // Eq. 7: ln(W_f / W_f,0) = γ t, and γ doubles every 10 °C: 80 °C apart is a factor near 2^8.
  const double growth_hot = std::log(hot.health.fault_ratio[0] / 1e-4);
  const double growth_cold = std::log(cold.health.fault_ratio[0] / 1e-4);
  EXPECT_GT(growth_hot / growth_cold, 200.0);
  EXPECT_LT(growth_hot / growth_cold, 300.0);
  // More load, more copper loss, hotter windings, faster ageing.
  ActuatorHealth light = ActuatorHealth::initial(sc), heavy = ActuatorHealth::initial(sc);
  apply_segment(light, sc, default_law(), p, segment(1.0, 20.0, 0, 0.05));
  apply_segment(heavy, sc, default_law(), p, segment(1.0, 20.0, 0, 0.6));
  EXPECT_GT(heavy.winding_temp_c, light.winding_temp_c);
  EXPECT_GT(heavy.health.fault_ratio[0], light.health.fault_ratio[0]);
}

TEST(Degradation, EachMissionIsAppliedOnce) {
  const plant::PlantParams p = plant::default_params();
  const ActuatorScenario sc = degrading();
  ActuatorHealth h = ActuatorHealth::initial(sc);
  const std::vector<SegmentInput> m0{segment(0.1, 10.0, 0), segment(1.2, -54.0, 0), segment(0.2, 5.0, 0)};
  EXPECT_EQ(apply_missions(h, sc, default_law(), p, m0), 3u);
  const ActuatorHealth after = h;
  EXPECT_EQ(apply_missions(h, sc, default_law(), p, m0), 0u);  // a retried test carries them again
  EXPECT_EQ(h.health.fault_ratio[0], after.health.fault_ratio[0]);
  EXPECT_EQ(apply_missions(h, sc, default_law(), p, {segment(1.0, 0.0, 1)}), 1u);
  EXPECT_GT(h.health.fault_ratio[0], after.health.fault_ratio[0]);
  EXPECT_EQ(h.applied_through_mission, std::optional<uint32_t>(1));
}

TEST(Degradation, HealthyActuatorDoesNotDegradeAndStateRoundTripsExactly) {
  const plant::PlantParams p = plant::default_params();
  ActuatorScenario healthy;
  healthy.id = "b";
  ActuatorHealth h = ActuatorHealth::initial(healthy);
  apply_missions(h, healthy, default_law(), p, {segment(1.5, 30.0, 0, 0.4)});
  EXPECT_EQ(h.health.fault_ratio, (std::array<double, 3>{0.0, 0.0, 0.0}));
  ActuatorHealth d = ActuatorHealth::initial(degrading(1.7));
  apply_missions(d, degrading(1.7), default_law(), p, {segment(1.3, 12.5, 3, 0.3)});
  const auto restored = ActuatorHealth::deserialize(d.serialize());
  ASSERT_TRUE(restored) << restored.error;
  const ActuatorHealth& r = *restored;
  EXPECT_EQ(r.health.fault_ratio, d.health.fault_ratio);
  EXPECT_EQ(r.winding_temp_c, d.winding_temp_c);
  EXPECT_EQ(r.applied_through_mission, d.applied_through_mission);
  EXPECT_EQ(r.operated_h, d.operated_h);
}

}  // namespace
}  // namespace phm::ema_sim
