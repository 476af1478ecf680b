// scenario_test.cpp: scenario files parse, and every error names its line.
#include "phm/ema_sim/scenario.hpp"

#include <gtest/gtest.h>

namespace phm::ema_sim {
namespace {

TEST(Scenario, ParsesSectionsAndKeys) {
  const auto parsed = parse_scenario(
      "# comment\nseed = 17\nsurface = aileron_r\n\n[actuator ema_r1]\nfault_phase = b  # trailing\n"
      "degradation_speed = 1.3\ninitial_fault_ratio = 2e-4\nmagnet_health = 0.7\n[actuator ema_r2]\nfault_phase = none\n",
      "t.scn");
  ASSERT_TRUE(parsed) << parsed.error;
  const Scenario& s = *parsed;
  EXPECT_EQ(s.seed, 17u);
  EXPECT_EQ(s.surface, "aileron_r");
  ASSERT_EQ(s.actuators.size(), 2u);
  const ActuatorScenario* a = s.find("ema_r1");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->fault_phase, std::optional<int>(1));
  EXPECT_DOUBLE_EQ(a->degradation_speed, 1.3);
  EXPECT_DOUBLE_EQ(a->initial_fault_ratio, 2e-4);
  EXPECT_DOUBLE_EQ(a->magnet_health, 0.7);
  EXPECT_FALSE(s.find("ema_r2")->fault_phase.has_value());
  EXPECT_EQ(s.find("nobody"), nullptr);
}

void expect_error_at(const std::string& text, const std::string& where, const std::string& what) {
  const auto s = parse_scenario(text, "bad.scn");
  EXPECT_FALSE(s) << "accepted: " << text;
  EXPECT_NE(s.error.find("bad.scn:" + where + ":"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find(what), std::string::npos) << s.error;
}

TEST(Scenario, ErrorsNameTheLine) {
  expect_error_at("seed = 1\n[actuator a]\nfault_phase = d\n", "3", "fault_phase");
  expect_error_at("seed = x\n[actuator a]\n", "1", "not a number");
  expect_error_at("seed = 1\n[actuator a]\n\ndegradation_speed = -1\n", "4", "outside");
  expect_error_at("seed = 1\n[actuator a]\ncolour = red\n", "3", "unknown key 'colour'");
  expect_error_at("seed = 1\n[sensor a]\n", "2", "unknown section");
  expect_error_at("seed = 1\n[actuator a]\n[actuator a]\n", "3", "defined twice");
  expect_error_at("seed = 1\n[actuator a\n", "2", "must end with");
  expect_error_at("seed = 1\n[actuator a]\nfault_phase\n", "3", "expected 'key = value'");
  expect_error_at("seed = 1\n[actuator a]\nfault_phase = a\nfault_phase = b\n", "4", "given twice");
  expect_error_at("seed = 1\n", "1", "no [actuator ID] section");
  expect_error_at("speed = 1\n[actuator a]\n", "1", "unknown key 'speed'");
}

TEST(Scenario, MissingFileIsAnError) {
  const auto s = load_scenario("/nonexistent/phm.scn");
  EXPECT_FALSE(s);
  EXPECT_NE(s.error.find("/nonexistent/phm.scn: cannot open"), std::string::npos) << s.error;
}

}  // namespace
}  // namespace phm::ema_sim
