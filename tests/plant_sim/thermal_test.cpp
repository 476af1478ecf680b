// Eq. 4 segment function for the mission simulator (issue 4).
#include <cmath>

#include <gtest/gtest.h>

#include "phm/plant_sim/thermal.hpp"

namespace phm::plant {
namespace {

TEST(SegmentThermal, ConstantLossesGiveTheFirstOrderStep) {
  PlantParams p = default_params();
  p.motor.resistance_temp_coeff_per_k = 0.0;  // constant losses: textbook first-order response
  const double i = 5.0, loss = 3 * i * i * p.motor.phase_resistance_ohm;
  const double tau = p.thermal.capacitance_j_per_k / p.thermal.conductance_w_per_k;
  const double rise = loss / p.thermal.conductance_w_per_k;
  const SegmentThermalResult r = segment_winding_temperature(p, tau, 10.0, i, 10.0);
  EXPECT_NEAR(r.final_winding_temp_c - 10.0, rise * (1 - std::exp(-1.0)), 1e-9 * rise);
  EXPECT_NEAR(r.mean_winding_temp_c - 10.0, rise * (1 - (1 - std::exp(-1.0))), 1e-9 * rise);
}

TEST(SegmentThermal, LongSegmentReachesSteadyStateWithHotResistance) {
  const PlantParams p = default_params();
  const double i = 4.0, ta = -20.0;
  const SegmentThermalResult r = segment_winding_temperature(p, 1e6, ta, i, ta);
  const double t = r.final_winding_temp_c;
  const double loss = 3 * i * i * p.motor.phase_resistance_ohm *
                      (1 + p.motor.resistance_temp_coeff_per_k * (t - p.motor.reference_temp_c));
  EXPECT_NEAR(loss, p.thermal.conductance_w_per_k * (t - ta), 1e-9 * loss);
}

TEST(SegmentThermal, SegmentsChainAndZeroDurationKeepsTheTemperature) {
  const PlantParams p = default_params();
  const SegmentThermalResult a = segment_winding_temperature(p, 600, 15, 3.0, 15);
  const SegmentThermalResult b = segment_winding_temperature(p, 600, 15, 3.0, a.final_winding_temp_c);
  const SegmentThermalResult ab = segment_winding_temperature(p, 1200, 15, 3.0, 15);
  EXPECT_NEAR(b.final_winding_temp_c, ab.final_winding_temp_c, 1e-9);
  EXPECT_NEAR(0.5 * (a.mean_winding_temp_c + b.mean_winding_temp_c), ab.mean_winding_temp_c, 1e-9);
  EXPECT_DOUBLE_EQ(segment_winding_temperature(p, 0, 15, 3.0, 40).mean_winding_temp_c, 40.0);
}

TEST(SegmentThermal, RejectsThermalRunawayAndBadInput) {
  const PlantParams p = default_params();
  EXPECT_THROW(segment_winding_temperature(p, 10, 20, 1000.0, 20), std::invalid_argument);
  EXPECT_THROW(segment_winding_temperature(p, -1, 20, 1.0, 20), std::invalid_argument);
}

TEST(SegmentThermal, CurrentForForceUsesTheTransmission) {
  const PlantParams p = default_params();
  const double i = phase_current_rms_for_force(p, 4000.0);
  EXPECT_NEAR(i, 4000.0 / (2513.27 * 0.95 * 0.90) / torque_constant_nm_per_a(p) / std::sqrt(2.0), 1e-3);
}

}  // namespace
}  // namespace phm::plant
