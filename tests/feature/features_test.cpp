// features_test.cpp: Eq. 14-16, Eq. 28 and the sequence components against hand-computed values.
#include "phm/feature/features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "signals.hpp"

namespace phm::feature {
namespace {

using test::sequence_set;
using test::unbalanced;
using test::view_of;
constexpr double kFs = 10000.0;
constexpr std::size_t kN = 5000;  // the 0.5 s acquisition window at 10 kHz

TEST(Features, RmsFeaturesOfUnbalancedSinusoidsMatchEq14To16) {
  // 50 Hz over 0.5 s: 25 whole cycles, so RMS_p = A_p / sqrt(2) exactly.
  const auto i = unbalanced(kN, kFs, 50.0, 1.2, 1.0, 0.9);
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  const double s2 = std::sqrt(2.0);
  EXPECT_NEAR(f.rms_a[0], 1.2 / s2, 1e-6);
  EXPECT_NEAR(f.rms_a[1], 1.0 / s2, 1e-6);
  EXPECT_NEAR(f.rms_a[2], 0.9 / s2, 1e-6);
  EXPECT_NEAR(f.f1, (1.2 + 1.0 + 0.9) / 3.0 / s2, 1e-6);
  // dRMS = [0.2, 0.3, 0.1] / sqrt(2)
  EXPECT_NEAR(f.f2, 0.2 / s2, 1e-6);
  EXPECT_NEAR(f.f3, 0.2 / s2, 1e-6);
}

TEST(Features, ConstantCurrentsGiveExactRmsAndNoSequenceEstimate) {
  test::ThreePhase i{std::vector<float>(64, 2.0f), std::vector<float>(64, -1.0f), std::vector<float>(64, -1.0f)};
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  EXPECT_DOUBLE_EQ(f.f1, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.f2, 2.0 / 3.0);  // dRMS = [1, 1, 0]
  EXPECT_DOUBLE_EQ(f.f3, 1.0);
  EXPECT_EQ(f.sequence_status, SequenceStatus::kNoAlternatingSignal);
  EXPECT_TRUE(std::isnan(f.i_neg_a));
  EXPECT_TRUE(std::isnan(f.neg_seq_ratio));
  EXPECT_TRUE(std::isnan(feature_value(f, "i_neg").value()));
}

TEST(Features, BalancedSetHasNoNegativeSequence) {
  const auto i = sequence_set(kN, kFs, 47.3, std::polar(5.0, 0.4), {0.0, 0.0});
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  ASSERT_EQ(f.sequence_status, SequenceStatus::kOk);
  EXPECT_NEAR(f.fundamental_hz, 47.3, 1e-4);
  EXPECT_NEAR(f.i_pos_a, 5.0, 1e-5);
  EXPECT_LT(f.i_neg_a, 1e-5);
  EXPECT_LT(f.neg_seq_ratio, 2e-6);
}

TEST(Features, OnePhaseAmplitudeStepGivesFortescueValues) {
  // Xa = 1.2, Xb = a^2, Xc = a  ->  I1 = (1.2 + 2) / 3, I2 = (1.2 - 1) / 3.
  const auto i = unbalanced(kN, kFs, 50.0, 1.2, 1.0, 1.0);
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  ASSERT_EQ(f.sequence_status, SequenceStatus::kOk);
  EXPECT_NEAR(f.i_pos_a, 3.2 / 3.0, 1e-6);
  EXPECT_NEAR(f.i_neg_a, 0.2 / 3.0, 1e-6);
  EXPECT_NEAR(f.neg_seq_ratio, 0.0625, 1e-6);
}

TEST(Features, InjectedNegativeSequenceIsRecoveredAtNonIntegerCycles) {
  // 33.7 Hz over 0.5 s = 16.85 cycles: a bin-frequency DFT would leak; least squares must not.
  const auto i = sequence_set(kN, kFs, 33.7, std::polar(10.0, 1.0), std::polar(0.5, -2.0));
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  ASSERT_EQ(f.sequence_status, SequenceStatus::kOk);
  EXPECT_NEAR(f.electrical_cycles, 16.85, 1e-4);
  EXPECT_NEAR(f.i_pos_a, 10.0, 1e-4);
  EXPECT_NEAR(f.i_neg_a, 0.5, 1e-4);
  EXPECT_NEAR(f.neg_seq_ratio, 0.05, 1e-5);
}

TEST(Features, LowElectricalFrequencyWithFewCyclesIsStillExact) {
  // 2.6 Hz over 0.5 s = 1.3 cycles, with a DC offset on every phase (the offset is a regressor).
  const auto i = sequence_set(kN, kFs, 2.6, std::polar(4.0, 0.3), std::polar(0.4, 2.5), 0.7);
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  ASSERT_EQ(f.sequence_status, SequenceStatus::kOk);
  EXPECT_NEAR(f.electrical_cycles, 1.3, 1e-3);
  EXPECT_NEAR(f.i_pos_a, 4.0, 1e-3);
  EXPECT_NEAR(f.i_neg_a, 0.4, 1e-3);
}

TEST(Features, BelowMinCyclesTheSequenceFeaturesAreNaN) {
  const auto i = sequence_set(kN, kFs, 1.2, std::polar(4.0, 0.3), std::polar(0.4, 2.5));  // 0.6 cycles
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  EXPECT_EQ(f.sequence_status, SequenceStatus::kTooFewCycles);
  EXPECT_TRUE(std::isnan(f.i_pos_a));
  EXPECT_TRUE(std::isnan(f.i_neg_a));
  EXPECT_TRUE(std::isnan(f.neg_seq_ratio));
  EXPECT_FALSE(std::isnan(f.f1));  // the RMS features do not need a cycle
}

TEST(Features, BackwardRotationSwapsTheSequences) {
  // Phases b and c exchanged: the field turns backwards; the machine-relative sequences are unchanged.
  auto i = sequence_set(kN, kFs, 40.0, std::polar(6.0, 0.0), std::polar(0.3, 1.0));
  std::swap(i.b, i.c);
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  ASSERT_EQ(f.sequence_status, SequenceStatus::kOk);
  EXPECT_NEAR(f.fundamental_hz, -40.0, 1e-4);
  EXPECT_NEAR(f.i_pos_a, 6.0, 1e-4);
  EXPECT_NEAR(f.i_neg_a, 0.3, 1e-4);
}

TEST(Features, NoiseOnABalancedSetLeavesASmallNegativeSequence) {
  auto i = sequence_set(kN, kFs, 50.0, std::polar(5.0, 0.0), {0.0, 0.0});
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (auto* ph : {&i.a, &i.b, &i.c}) {
    for (float& v : *ph) v += static_cast<float>(noise(rng));
  }
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  ASSERT_EQ(f.sequence_status, SequenceStatus::kOk);
  // Least-squares phasor error ~ sigma sqrt(2 / n) = 1e-3 A per phase; |I2| is a third of three such.
  EXPECT_LT(f.i_neg_a, 5e-3);
  EXPECT_NEAR(f.i_pos_a, 5.0, 5e-3);
}

TEST(Features, FvIsTheSampleStdOfVoltageNormalisedResidualsEq28) {
  // Residual i - ihat is DC (1, 2, 3) A, voltage DC 9.9 V, V_off 0.1 V -> ratios 0.1, 0.2, 0.3.
  const std::size_t n = 32;
  const std::vector<float> ihat(n, 0.5f), v(n, 9.9f);
  const std::vector<float> ia(n, 1.5f), ib(n, 2.5f), ic(n, 3.5f);
  WindowView w;
  w.actuator_id = "ema_left";
  w.sample_rate_hz = kFs;
  w.i_a = ia;
  w.i_b = ib;
  w.i_c = ic;
  w.v_a = v;
  w.v_b = v;
  w.v_c = v;
  w.ihat_a = ihat;
  w.ihat_b = ihat;
  w.ihat_c = ihat;
  FeatureOptions opt;
  opt.v_off_v = 0.1;
  EXPECT_NEAR(compute_features(w, opt).fv, 0.1, 1e-7);
  opt.fv_std = StdKind::kPopulation;
  EXPECT_NEAR(compute_features(w, opt).fv, 0.1 * std::sqrt(2.0 / 3.0), 1e-7);
}

TEST(Features, FvAndZNegAreNaNWithoutVoltages) {
  const auto i = unbalanced(kN, kFs, 50.0, 1.2, 1.0, 1.0);
  const Features f = compute_features(view_of(i, kFs), FeatureOptions{});
  EXPECT_TRUE(std::isnan(f.fv));
  EXPECT_TRUE(std::isnan(f.z_neg_ohm));
  EXPECT_FALSE(std::isnan(f.i_neg_a));
}

TEST(Features, NegativeSequenceImpedanceIsV2OverI2) {
  const auto i = sequence_set(kN, kFs, 50.0, std::polar(10.0, 0.0), std::polar(0.5, 0.7));
  const auto v = sequence_set(kN, kFs, 50.0, std::polar(100.0, 0.2), std::polar(2.0, 1.9));
  WindowView w = view_of(i, kFs);
  w.v_a = v.a;
  w.v_b = v.b;
  w.v_c = v.c;
  const Features f = compute_features(w, FeatureOptions{});
  EXPECT_NEAR(f.z_neg_ohm, 4.0, 1e-4);
  EXPECT_TRUE(std::isnan(f.fv));  // no theoretical currents
}

TEST(Features, FeatureValueSelectsEveryNamedFeature) {
  const auto i = sequence_set(kN, kFs, 50.0, std::polar(10.0, 0.0), std::polar(0.5, 0.7));
  const auto v = sequence_set(kN, kFs, 50.0, std::polar(100.0, 0.2), std::polar(2.0, 1.9));
  WindowView w = view_of(i, kFs);
  w.v_a = v.a;
  w.v_b = v.b;
  w.v_c = v.c;
  w.ihat_a = v.a;
  w.ihat_b = v.b;
  w.ihat_c = v.c;
  const Features f = compute_features(w, FeatureOptions{});
  const std::pair<std::string_view, double> expected[] = {{"f1", f.f1},
                                                          {"f2", f.f2},
                                                          {"f3", f.f3},
                                                          {"fv", f.fv},
                                                          {"i_pos", f.i_pos_a},
                                                          {"i_neg", f.i_neg_a},
                                                          {"neg_seq_ratio", f.neg_seq_ratio},
                                                          {"z_neg", f.z_neg_ohm}};
  ASSERT_EQ(std::size(expected), kFeatureNames.size());
  for (const auto& [name, value] : expected) {
    EXPECT_TRUE(is_feature_name(name)) << name;
    ASSERT_TRUE(feature_value(f, name).has_value()) << name;
    EXPECT_EQ(*feature_value(f, name), value) << name;
    EXPECT_TRUE(std::isfinite(value)) << name;
  }
  EXPECT_FALSE(feature_value(f, "f4").has_value());
  EXPECT_FALSE(feature_value(f, "").has_value());
  EXPECT_FALSE(is_feature_name("F1"));
}

}  // namespace
}  // namespace phm::feature
