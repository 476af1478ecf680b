// plant_windows_test.cpp: the features on windows of the plant model (plant_sim, §3), not only on
// synthetic sinusoids: real PWM-averaged currents with sensor noise and quantisation, the §4 test
// (ramp at 20 % of maximum speed, 0.5 s acquisition) and the §4.1 variations (the seed draws ambient
// temperature, parameter spread and the load step).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "phm/feature/features.hpp"
#include "phm/plant_sim/pair_test.hpp"

namespace phm::feature {
namespace {

struct PlantCase {
  Features features;
  plant::PairTestResult result;
};

PlantCase run(double fault_ratio_a, std::uint64_t seed) {
  plant::HealthState monitored, opposing;
  monitored.fault_ratio = {fault_ratio_a, 0.0, 0.0};
  plant::TestOptions options;
  options.seed = seed;
  PlantCase c{{}, plant::run_pair_test(plant::default_params(), monitored, opposing, options)};
  const plant::AcquisitionWindow& w = c.result.monitored;
  const WindowView v = make_view(w, "ema_left", seed, 1.0);
  const auto rejection = validate_window(v, ValidationLimits{});
  EXPECT_FALSE(rejection.has_value()) << rejection->message;
  if (!rejection) c.features = compute_features(v, FeatureOptions{});
  return c;
}

constexpr std::uint64_t kSeeds[] = {1, 2, 3, 4};
constexpr double kFaultRatios[] = {0.0, 0.1, 0.2, 0.3};

TEST(PlantWindows, FundamentalMatchesTheMotorSpeedOfTheRamp) {
  const int pole_pairs = plant::default_params().motor.pole_pairs;
  for (std::uint64_t seed : kSeeds) {
    const PlantCase c = run(0.0, seed);
    ASSERT_EQ(c.features.sequence_status, SequenceStatus::kOk);
    const double expected_hz = c.result.monitored_truth.mean_motor_speed_rad_s * pole_pairs / (2.0 * std::numbers::pi);
    // Signed: the ramp direction sets the rotation; the magnitude must match the mean speed.
    EXPECT_NEAR(std::abs(c.features.fundamental_hz), std::abs(expected_hz), 0.01 * std::abs(expected_hz))
        << "seed " << seed;
    EXPECT_GT(c.features.electrical_cycles, 10.0);  // ~32 cycles at 20 % speed in 0.5 s
  }
}

TEST(PlantWindows, NegativeSequenceAndFvGrowWithTheFaultRatio) {
  for (std::uint64_t seed : kSeeds) {
    double previous_ratio = -1.0, previous_fv = -1.0;
    for (double wf : kFaultRatios) {
      const Features f = run(wf, seed).features;
      EXPECT_GT(f.neg_seq_ratio, previous_ratio) << "seed " << seed << " W_f " << wf;
      EXPECT_GT(f.fv, previous_fv) << "seed " << seed << " W_f " << wf;
      previous_ratio = f.neg_seq_ratio;
      previous_fv = f.fv;
    }
  }
}

TEST(PlantWindows, NegativeSequenceRatioSeparatesWf01FromEveryHealthyVariation) {
  // Healthy windows under the §4.1 variations of four seeds (ambient -40..40 C, parameter spread, load
  // step) against W_f = 0.1 on the same seeds: the smallest faulty value exceeds the largest healthy one.
  double max_healthy = 0.0, min_faulty = 1.0;
  for (std::uint64_t seed : kSeeds) {
    max_healthy = std::max(max_healthy, run(0.0, seed).features.neg_seq_ratio);
    min_faulty = std::min(min_faulty, run(0.1, seed).features.neg_seq_ratio);
  }
  EXPECT_LT(max_healthy, 0.002);
  EXPECT_GT(min_faulty, 2.0 * max_healthy);
}

}  // namespace
}  // namespace phm::feature
