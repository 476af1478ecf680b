// window_validation_test.cpp: every rejection reason, and that a clean window passes.
#include "phm/feature/window.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "signals.hpp"

namespace phm::feature {
namespace {

constexpr double kFs = 10000.0;

class WindowValidation : public ::testing::Test {
 protected:
  WindowValidation() : i_(test::unbalanced(100, kFs, 50.0, 1.0, 1.0, 1.0)), v_(i_), ihat_(i_) {}
  WindowView full() const {
    WindowView w = test::view_of(i_, kFs);
    w.v_a = v_.a;
    w.v_b = v_.b;
    w.v_c = v_.c;
    w.ihat_a = ihat_.a;
    w.ihat_b = ihat_.b;
    w.ihat_c = ihat_.c;
    return w;
  }
  RejectionReason reason_of(const WindowView& w, const ValidationLimits& l = {}) const {
    const auto r = validate_window(w, l);
    EXPECT_TRUE(r.has_value());
    if (!r) return RejectionReason::kTooManyActuators;  // any; the EXPECT above already failed
    EXPECT_FALSE(r->message.empty());
    return r->reason;
  }
  test::ThreePhase i_, v_, ihat_;
};

TEST_F(WindowValidation, CleanWindowsWithAndWithoutVoltagesPass) {
  EXPECT_FALSE(validate_window(full(), {}).has_value());
  EXPECT_FALSE(validate_window(test::view_of(i_, kFs), {}).has_value());
}

TEST_F(WindowValidation, EmptyActuatorIdIsRejected) {
  WindowView w = full();
  w.actuator_id = "";
  EXPECT_EQ(reason_of(w), RejectionReason::kEmptyActuatorId);
}

TEST_F(WindowValidation, ActuatorIdOf64CharactersIsRejectedAnd63Pass) {
  const std::string id63(63, 'x'), id64(64, 'x');
  WindowView w = full();
  w.actuator_id = id63;
  EXPECT_FALSE(validate_window(w, {}).has_value());
  w.actuator_id = id64;
  EXPECT_EQ(reason_of(w), RejectionReason::kActuatorIdTooLong);
}

TEST_F(WindowValidation, ControlCharacterInIdIsRejected) {
  const std::string id("ema\nleft");
  WindowView w = full();
  w.actuator_id = id;
  EXPECT_EQ(reason_of(w), RejectionReason::kActuatorIdNotPrintable);
}

TEST_F(WindowValidation, ActuatorNotInAllowListIsRejected) {
  ValidationLimits l;
  l.allowed_actuators = {"ema_right"};
  EXPECT_EQ(reason_of(full(), l), RejectionReason::kUnknownActuator);
  l.allowed_actuators.push_back("ema_left");
  EXPECT_FALSE(validate_window(full(), l).has_value());
}

TEST_F(WindowValidation, NonPositiveOrNonFiniteSampleRateIsRejected) {
  for (double fs : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    WindowView w = full();
    w.sample_rate_hz = fs;
    EXPECT_EQ(reason_of(w), RejectionReason::kBadSampleRate) << fs;
  }
}

TEST_F(WindowValidation, NegativeOrNonFiniteFlightHoursAreRejected) {
  for (double h : {-0.5, std::numeric_limits<double>::quiet_NaN()}) {
    WindowView w = full();
    w.flight_hours = h;
    EXPECT_EQ(reason_of(w), RejectionReason::kBadFlightHours) << h;
  }
}

TEST_F(WindowValidation, PhasesOfUnequalLengthAreRejected) {
  WindowView w = full();
  w.i_c = w.i_c.first(99);
  EXPECT_EQ(reason_of(w), RejectionReason::kPhaseLengthMismatch);
}

TEST_F(WindowValidation, SampleCountBoundsAreEnforced) {
  ValidationLimits l;
  l.min_samples = 101;
  EXPECT_EQ(reason_of(full(), l), RejectionReason::kTooFewSamples);
  l.min_samples = 100;
  EXPECT_FALSE(validate_window(full(), l).has_value());
  l.max_samples = 99;
  EXPECT_EQ(reason_of(full(), l), RejectionReason::kTooManySamples);
  WindowView empty = full();
  empty.i_a = {};
  empty.i_b = {};
  empty.i_c = {};
  empty.v_a = {};
  empty.v_b = {};
  empty.v_c = {};
  empty.ihat_a = {};
  empty.ihat_b = {};
  empty.ihat_c = {};
  EXPECT_EQ(reason_of(empty), RejectionReason::kTooFewSamples);
}

TEST_F(WindowValidation, PartialOrShortVoltagesAreRejected) {
  WindowView w = full();
  w.v_b = {};
  EXPECT_EQ(reason_of(w), RejectionReason::kVoltageLengthMismatch);
  w = full();
  w.v_a = w.v_a.first(50);
  w.v_b = w.v_b.first(50);
  w.v_c = w.v_c.first(50);
  EXPECT_EQ(reason_of(w), RejectionReason::kVoltageLengthMismatch);
}

TEST_F(WindowValidation, PartialTheoreticalCurrentsAreRejected) {
  WindowView w = full();
  w.ihat_c = w.ihat_c.first(10);
  EXPECT_EQ(reason_of(w), RejectionReason::kTheoreticalCurrentLengthMismatch);
}

TEST_F(WindowValidation, NaNOrInfinityInAnyChannelIsRejectedWithItsName) {
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
  const char* names[] = {"i_a", "i_b", "i_c", "v_a", "v_b", "v_c", "ihat_a", "ihat_b", "ihat_c"};
  for (float value : bad) {
    for (int ch = 0; ch < 9; ++ch) {
      test::ThreePhase i = i_, v = v_, ih = ihat_;
      std::vector<float>* channels[] = {&i.a, &i.b, &i.c, &v.a, &v.b, &v.c, &ih.a, &ih.b, &ih.c};
      (*channels[ch])[37] = value;
      WindowView w = test::view_of(i, kFs);
      w.v_a = v.a;
      w.v_b = v.b;
      w.v_c = v.c;
      w.ihat_a = ih.a;
      w.ihat_b = ih.b;
      w.ihat_c = ih.c;
      const auto r = validate_window(w, {});
      ASSERT_TRUE(r.has_value());
      EXPECT_EQ(r->reason, RejectionReason::kNonFiniteSample);
      EXPECT_NE(r->message.find(std::string(names[ch]) + "[37]"), std::string::npos) << r->message;
    }
  }
}

// The check runs 16 samples, then 4, then one at a time: a bad value is found at every position of a
// channel whose length is none of those multiples, and the extreme finite values pass.
TEST_F(WindowValidation, NonFiniteIsFoundAtEveryPositionAndExtremeFiniteValuesPass) {
  constexpr std::size_t kN = 16 * 3 + 4 + 3;
  const float extremes[] = {std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                            std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(), -0.0f};
  const std::vector<float> clean(i_.c.begin(), i_.c.begin() + kN);
  // The window's first kN samples with `value` at `pos` of i_c.
  auto validate_with = [&](std::size_t pos, float value) {
    std::vector<float> c = clean;
    c[pos] = value;
    WindowView w = test::view_of(i_, kFs);
    w.i_a = w.i_a.first(kN);
    w.i_b = w.i_b.first(kN);
    w.i_c = c;
    return validate_window(w, {});
  };
  for (std::size_t pos = 0; pos < kN; ++pos) {
    for (float value : extremes) EXPECT_FALSE(validate_with(pos, value).has_value()) << value << " at " << pos;
    for (float value : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::quiet_NaN()}) {
      const auto r = validate_with(pos, value);
      ASSERT_TRUE(r.has_value()) << value << " at " << pos;
      EXPECT_EQ(r->reason, RejectionReason::kNonFiniteSample);
      EXPECT_NE(r->message.find("i_c[" + std::to_string(pos) + "]"), std::string::npos) << r->message;
    }
  }
}

TEST(RejectionReasonNames, EveryReasonHasADistinctSnakeCaseName) {
  std::set<std::string_view> names;
  for (std::size_t k = 0; k < kRejectionReasonCount; ++k) {
    const std::string_view name = to_string(static_cast<RejectionReason>(k));
    EXPECT_NE(name, "unknown_reason");
    EXPECT_TRUE(names.insert(name).second) << name;
  }
}

}  // namespace
}  // namespace phm::feature
