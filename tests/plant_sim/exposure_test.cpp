// The shared thermal-exposure library (plant_sim/exposure.hpp): the Arrhenius-equivalent time of the
// flown segments, used by ema-sim's fault growth and by the exposure prognoser.
#include "phm/plant_sim/exposure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace phm::plant {
namespace {

// The steady winding temperature at a constant ambient and load (a very long segment).
double steady_winding_temp(const PlantParams& p, double ambient_c, double load) {
  return segment_winding_temperature(p, 1e7, ambient_c, phase_current_rms_for_load(p, load), ambient_c)
      .final_winding_temp_c;
}

TEST(Exposure, AtConstantTemperatureExposureIsHoursTimesTheArrheniusFactor) {
  const PlantParams p = default_params();
  const ArrheniusLaw law{0.0693, 15.0, 12};
  const double ambient = 10.0, load = 0.3;
  const double t_ss = steady_winding_temp(p, ambient, load);
  ExposureClock clock;
  clock.winding_temp_c = t_ss;  // already at its steady state: the temperature stays constant
  const double hours[] = {0.1, 1.5, 7.25};
  double total = 0.0;
  for (double h : hours) {
    clock.apply(p, law, FlightSegment{h, ambient, ambient, load});
    total += h;
    EXPECT_NEAR(clock.exposure_h, total * std::exp(law.alpha_per_c * (t_ss - law.reference_temp_c)),
                1e-9 * clock.exposure_h);
  }
  EXPECT_DOUBLE_EQ(clock.operated_h, total);
  EXPECT_NEAR(clock.winding_temp_c, t_ss, 1e-9);
}

TEST(Exposure, WithoutTemperatureDependenceExposureIsFlightHours) {
  const PlantParams p = default_params();
  const ArrheniusLaw law{0.0, 0.0, 7};
  ExposureClock clock;
  clock.apply(p, law, FlightSegment{0.2, -30.0, -10.0, 0.35});
  clock.apply(p, law, FlightSegment{1.1, -54.0, -54.0, 0.1});
  clock.apply(p, law, FlightSegment{0.15, -10.0, 35.0, 0.3});
  EXPECT_NEAR(clock.exposure_h, 1.45, 1e-12);
  EXPECT_NEAR(clock.operated_h, 1.45, 1e-12);
}

TEST(Exposure, TheSubSegmentsCoverTheSegmentAndSumToItsExposure) {
  const PlantParams p = default_params();
  const ArrheniusLaw law{};
  double temp = 20.0;
  double dt_sum = 0.0, e_sum = 0.0;
  int visits = 0;
  const SegmentExposure e = walk_segment(p, law, FlightSegment{0.9, 30.0, -20.0, 0.5}, temp,
                                         [&](double dt, double mean_t, double factor) {
                                           dt_sum += dt;
                                           e_sum += dt * factor;
                                           EXPECT_NEAR(factor, std::exp(law.alpha_per_c * mean_t), 1e-12 * factor);
                                           ++visits;
                                         });
  EXPECT_EQ(visits, law.substeps_per_segment);
  EXPECT_NEAR(dt_sum, 0.9, 1e-12);
  EXPECT_NEAR(e.exposure_h, e_sum, 1e-12 * e_sum);
  EXPECT_DOUBLE_EQ(e.final_winding_temp_c, temp);
}

TEST(Exposure, AHotHourAgesMoreThanAColdOne) {
  const PlantParams p = default_params();
  const ArrheniusLaw law{};
  ExposureClock hot, cold;
  hot.apply(p, law, FlightSegment{1.0, 40.0, 40.0, 0.3});
  cold.apply(p, law, FlightSegment{1.0, -40.0, -40.0, 0.3});
  // e^{α ΔT}: about 2^{8} for 80 °C at 10 °C per doubling (less: both start at 20 °C).
  EXPECT_GT(hot.exposure_h / cold.exposure_h, 30.0);
}

TEST(Exposure, EachMissionIsAppliedOnce) {
  const PlantParams p = default_params();
  const ArrheniusLaw law{};
  const std::vector<ReportedSegment> first = {{0.1, 10, 0, 0.3, 1}, {1.0, -54, -54, 0.1, 1}, {0.2, 0, 15, 0.3, 1}};
  std::vector<ReportedSegment> second = first;  // a retried test carries mission 1 again, then mission 2
  second.push_back({0.1, 15, 5, 0.3, 2});
  ExposureClock a, b;
  EXPECT_EQ(a.apply_missions(p, law, first), 3u);
  EXPECT_EQ(a.apply_missions(p, law, first), 0u);  // the second test of the same check
  EXPECT_EQ(a.apply_missions(p, law, second), 1u);
  for (const ReportedSegment& s : second) b.apply(p, law, s.flight());
  EXPECT_DOUBLE_EQ(a.exposure_h, b.exposure_h);
  EXPECT_DOUBLE_EQ(a.operated_h, 1.4);
  ASSERT_TRUE(a.applied_through_mission);
  EXPECT_EQ(*a.applied_through_mission, 2u);
}

TEST(Exposure, ImpossibleSegmentsThrow) {
  const PlantParams p = default_params();
  ExposureClock clock;
  EXPECT_THROW(clock.apply(p, ArrheniusLaw{}, FlightSegment{-1.0, 0, 0, 0.2}), std::invalid_argument);
  EXPECT_THROW(clock.apply(p, ArrheniusLaw{}, FlightSegment{1.0, NAN, 0, 0.2}), std::invalid_argument);
}

}  // namespace
}  // namespace phm::plant
