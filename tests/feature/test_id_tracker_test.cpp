// test_id_tracker_test.cpp: strictly increasing test ids per actuator, the stored rows, the older JSON
// document's round trip.
#include "phm/feature/test_id_tracker.hpp"

#include <gtest/gtest.h>

#include "signals.hpp"

namespace phm::feature {
namespace {

TEST(TestIdTracker, IncreasingIdsAreAcceptedRepeatedAndOlderAreRejected) {
  TestIdTracker t;
  EXPECT_FALSE(t.check_and_accept("ema_left", 5).has_value());
  EXPECT_FALSE(t.check_and_accept("ema_left", 7).has_value());
  const auto repeated = t.check_and_accept("ema_left", 7);
  ASSERT_TRUE(repeated.has_value());
  EXPECT_EQ(repeated->reason, RejectionReason::kRepeatedTestId);
  const auto older = t.check_and_accept("ema_left", 6);
  ASSERT_TRUE(older.has_value());
  EXPECT_EQ(older->reason, RejectionReason::kOutOfOrderTestId);
  EXPECT_EQ(t.last_test_id("ema_left"), 7u);
}

TEST(TestIdTracker, ActuatorsAreTrackedIndependently) {
  TestIdTracker t;
  EXPECT_FALSE(t.check_and_accept("ema_left", 10).has_value());
  EXPECT_FALSE(t.check_and_accept("ema_right", 3).has_value());
  EXPECT_FALSE(t.check_and_accept("ema_right", 4).has_value());
  EXPECT_EQ(t.last_test_id("ema_left"), 10u);
  EXPECT_EQ(t.last_test_id("ema_right"), 4u);
  EXPECT_FALSE(t.last_test_id("ema_elevator").has_value());
}

TEST(TestIdTracker, ZeroAndMaximumIdsWork) {
  TestIdTracker t;
  EXPECT_FALSE(t.check_and_accept("a", 0).has_value());
  EXPECT_FALSE(t.check_and_accept("a", UINT64_MAX).has_value());
  EXPECT_EQ(t.check("a", UINT64_MAX)->reason, RejectionReason::kRepeatedTestId);
}

TEST(TestIdTracker, CapacityBoundRejectsNewActuatorsOnly) {
  TestIdTracker t(2);
  EXPECT_FALSE(t.check_and_accept("a", 1).has_value());
  EXPECT_FALSE(t.check_and_accept("b", 1).has_value());
  EXPECT_EQ(t.check_and_accept("c", 1)->reason, RejectionReason::kTooManyActuators);
  EXPECT_FALSE(t.check_and_accept("a", 2).has_value());
}

TEST(TestIdTracker, JsonRoundTripRestoresTheExactState) {
  TestIdTracker t(16);
  t.accept("ema_left", 12);
  t.accept("ema_right", UINT64_MAX - 1);
  const auto restored = TestIdTracker::from_json(t.to_json());
  ASSERT_TRUE(restored.ok()) << restored.error;
  EXPECT_EQ(*restored.value, t);
  EXPECT_EQ(restored.value->check("ema_right", UINT64_MAX - 1)->reason, RejectionReason::kRepeatedTestId);
}

TEST(TestIdTracker, MalformedJsonIsAReasonNotAnException) {
  for (const char* bad : {"", "{", "[]", "{\"version\":2,\"max_actuators\":4,\"last_test_id\":{}}",
                          "{\"version\":1,\"max_actuators\":-1,\"last_test_id\":{}}",
                          "{\"version\":1,\"max_actuators\":4,\"last_test_id\":[]}",
                          "{\"version\":1,\"max_actuators\":4,\"last_test_id\":{\"a\":-3}}",
                          "{\"version\":1,\"max_actuators\":4,\"last_test_id\":{\"a\":1.5}}",
                          "{\"version\":1,\"max_actuators\":1,\"last_test_id\":{\"a\":1,\"b\":2}}"}) {
    const auto r = TestIdTracker::from_json(bad);
    EXPECT_FALSE(r.ok()) << bad;
    EXPECT_FALSE(r.error.empty()) << bad;
  }
}

TEST(TestIdTracker, RestoreKeepsAStateAboveTheBoundAndTheBoundAppliesToNewActuators) {
  TestIdTracker t(2);
  t.restore("a", 4);
  t.restore("b", 7);
  t.restore("c", 1);  // a state built under a higher bound: kept whole
  t.restore("a", 5);  // a later row of the same actuator replaces the earlier one
  EXPECT_EQ(t.size(), 3u);
  EXPECT_EQ(t.last_test_id("a"), std::optional<std::uint64_t>(5));
  EXPECT_EQ(t.check("a", 5)->reason, RejectionReason::kRepeatedTestId);
  EXPECT_EQ(t.check("c", 0)->reason, RejectionReason::kOutOfOrderTestId);
  EXPECT_FALSE(t.check_and_accept("c", 2).has_value());
  EXPECT_EQ(t.check("d", 1)->reason, RejectionReason::kTooManyActuators);
  EXPECT_EQ(t.entries().size(), 3u);
  EXPECT_EQ(t.entries().at("c"), 2u);
}

TEST(TestIdTracker, StoredIdsAreDecimalTextAndAnythingElseIsRefused) {
  for (std::uint64_t v : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{150}, UINT64_MAX - 1, UINT64_MAX}) {
    EXPECT_EQ(decode_test_id(encode_test_id(v)), std::optional<std::uint64_t>(v)) << v;
  }
  EXPECT_EQ(encode_test_id(150), "150");
  EXPECT_EQ(decode_test_id("007"), std::optional<std::uint64_t>(7));
  for (const char* bad : {"", "-1", "+1", " 1", "1 ", "1.5", "1e3", "0x10", "abc", "18446744073709551616"}) {
    EXPECT_FALSE(decode_test_id(bad).has_value()) << "'" << bad << "'";
  }
}

TEST(ValidateAndTrack, AMalformedWindowDoesNotUseUpItsTestId) {
  const auto i = test::unbalanced(100, 10000.0, 50.0, 1.0, 1.0, 1.0);
  WindowView w = test::view_of(i, 10000.0);
  w.test_id = 3;
  TestIdTracker t;
  WindowView bad = w;
  bad.sample_rate_hz = 0.0;
  EXPECT_EQ(validate_and_track(bad, {}, t)->reason, RejectionReason::kBadSampleRate);
  EXPECT_FALSE(t.last_test_id("ema_left").has_value());
  EXPECT_FALSE(validate_and_track(w, {}, t).has_value());
  EXPECT_EQ(validate_and_track(w, {}, t)->reason, RejectionReason::kRepeatedTestId);
}

}  // namespace
}  // namespace phm::feature
