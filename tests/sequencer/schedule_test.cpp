// schedule_test.cpp: the mission profile of §5.1 and the check schedule of §4.
#include "phm/sequencer/check_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace phm::sequencer {
namespace {

TEST(MissionPlanner, ProfileOfSection51) {
  MissionPlanner p(11);
  double total = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const Mission m = p.next();
    EXPECT_EQ(m.index, static_cast<uint32_t>(i));
    ASSERT_EQ(m.flight.size(), 3u);
    EXPECT_GE(m.departure_ground_c, -40.0);
    EXPECT_LE(m.departure_ground_c, 40.0);
    EXPECT_EQ(m.flight[0].ambient_start_c, m.departure_ground_c);
    EXPECT_EQ(m.flight[0].ambient_end_c, -54.0);
    EXPECT_EQ(m.flight[1].ambient_start_c, -54.0);
    EXPECT_EQ(m.flight[2].ambient_end_c, m.arrival_ground_c);
    for (const Segment& s : m.flight) EXPECT_EQ(s.mission, m.index);
    total += m.duration_h();
  }
  EXPECT_NEAR(total / n, 1.5, 0.01);  // the paper's average flight
}

TEST(MissionPlanner, SeededAndResumable) {
  MissionPlanner a(5), b(5);
  for (int i = 0; i < 10; ++i) a.next();
  MissionPlanner c = MissionPlanner::deserialize(a.serialize());
  for (int i = 0; i < 10; ++i) b.next();
  for (int i = 0; i < 5; ++i) {
    const Mission x = a.next(), y = b.next(), z = c.next();
    EXPECT_EQ(x.duration_h(), y.duration_h());
    EXPECT_EQ(x.duration_h(), z.duration_h());
    EXPECT_EQ(x.arrival_ground_c, z.arrival_ground_c);
  }
}

TEST(CheckSchedule, FourTestsPerMissionRolesInverted) {
  CheckSchedule s(ScheduleConfig{"srf", "A", "B", 3, 1});
  std::vector<PlannedTest> tests;
  for (int mission = 0; mission < 3; ++mission) {
    for (int check = 0; check < 2; ++check) {
      for (int k = 0; k < 2; ++k) {
        auto t = s.next_test();
        ASSERT_TRUE(t);
        EXPECT_FALSE(s.next_test()) << "a second test while one is outstanding";
        tests.push_back(*t);
        ASSERT_TRUE(s.complete(t->test_id, false));
      }
      ASSERT_TRUE(s.between_checks());
      s.fly();
    }
  }
  ASSERT_EQ(tests.size(), 12u);
  for (std::size_t i = 0; i < tests.size(); ++i) {
    EXPECT_EQ(tests[i].test_id, i + 1);
    EXPECT_EQ(tests[i].monitored, i % 2 == 0 ? "A" : "B");
    EXPECT_EQ(tests[i].opposing, i % 2 == 0 ? "B" : "A");
    EXPECT_EQ(tests[i].kind, (i / 2) % 2 == 0 ? CheckKind::kPreFlight : CheckKind::kPostFlight);
  }
  // The post-flight check's first test carries the mission's flight segments, and the hours grow.
  EXPECT_TRUE(tests[0].segments.empty());
  EXPECT_EQ(tests[2].segments.size(), 3u);
  EXPECT_TRUE(tests[3].segments.empty());
  EXPECT_GT(tests[2].flight_hours, tests[1].flight_hours);
  EXPECT_EQ(tests[4].flight_hours, tests[3].flight_hours);  // ground turnaround: no operating time
  EXPECT_NE(tests[0].seed, tests[1].seed);
}

TEST(CheckSchedule, AbortedTestKeepsItsSegmentsForTheNext) {
  CheckSchedule s(ScheduleConfig{"srf", "A", "B", 3, 1});
  for (int k = 0; k < 2; ++k) s.complete(s.next_test()->test_id, false);
  s.fly();
  const PlannedTest first = *s.next_test();
  ASSERT_EQ(first.segments.size(), 3u);
  s.complete(first.test_id, true);
  const PlannedTest second = *s.next_test();
  EXPECT_EQ(second.segments.size(), 3u);
  EXPECT_EQ(s.tests_aborted(), 1u);
  EXPECT_FALSE(s.complete(first.test_id, false)) << "completing a test that is not outstanding";
}

TEST(CheckSchedule, RestartContinuesTheSameSequence) {
  const ScheduleConfig cfg{"srf", "A", "B", 9, 100};
  CheckSchedule a(cfg), b(cfg);
  auto step = [](CheckSchedule& s) {
    if (s.between_checks()) s.fly();
    auto t = s.next_test();
    s.complete(t->test_id, false);
    return *t;
  };
  for (int i = 0; i < 7; ++i) step(a), step(b);
  CheckSchedule c = CheckSchedule::deserialize(a.serialize(), cfg);
  for (int i = 0; i < 9; ++i) {
    const PlannedTest x = step(b), y = step(c);
    EXPECT_EQ(x.test_id, y.test_id);
    EXPECT_EQ(x.flight_hours, y.flight_hours);
    EXPECT_EQ(x.seed, y.seed);
    EXPECT_EQ(x.monitored, y.monitored);
    EXPECT_EQ(x.segments.size(), y.segments.size());
  }
  // A test outstanding when the process died is counted as aborted on restore.
  CheckSchedule d(cfg);
  auto t = d.next_test();
  ASSERT_TRUE(t);
  CheckSchedule e = CheckSchedule::deserialize(d.serialize(), cfg);
  EXPECT_EQ(e.tests_aborted(), 1u);
  EXPECT_EQ(e.next_test()->test_id, t->test_id + 1);
}

}  // namespace
}  // namespace phm::sequencer

namespace phm::sequencer {
namespace {

// Runs one check (its two tests) to completion.
void run_check(CheckSchedule& s) {
  for (int k = 0; k < 2; ++k) {
    const std::optional<PlannedTest> t = s.next_test();
    ASSERT_TRUE(t);
    ASSERT_TRUE(s.complete(t->test_id, false));
  }
}

// The rule phm-sequencer and phm-eval share: nothing flown during a check, the legs flown between checks,
// and the end after the post-flight check that reaches the hour limit (every mission flown is checked).
TEST(CheckSchedule, AdvanceFliesBetweenChecksAndEndsAfterThePostFlightCheckAtTheLimit) {
  CheckSchedule s(ScheduleConfig{});
  EXPECT_EQ(s.advance(1.0), 0.0);  // the first pre-flight check is due: nothing to fly
  double flown = 0.0;
  for (int mission = 0; mission < 100; ++mission) {
    run_check(s);  // pre-flight
    const std::optional<double> leg = s.advance(1.0);
    ASSERT_TRUE(leg) << "a pre-flight check never ends the run";
    EXPECT_GT(*leg, 0.0);  // the mission
    flown += *leg;
    EXPECT_EQ(s.advance(1.0), 0.0) << "the post-flight check is due";
    run_check(s);  // post-flight
    if (s.flight_hours() >= 1.0) {
      EXPECT_EQ(s.advance(1.0), std::nullopt);
      EXPECT_EQ(s.advance(0.0), 0.0) << "without a limit the ground turnaround (0 h) is flown";
      EXPECT_DOUBLE_EQ(flown, s.flight_hours());
      return;
    }
    ASSERT_EQ(s.advance(1.0), 0.0);  // the ground turnaround
  }
  FAIL() << "the hour limit was never reached";
}

}  // namespace
}  // namespace phm::sequencer
