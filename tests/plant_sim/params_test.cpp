// The documented parameter file and the strict loader.
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "phm/plant_sim/params.hpp"

namespace phm::plant {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

TEST(PlantParams, DocumentedFileLoadsToExactlyTheDefaults) {
  const auto p = load_params(PHM_PLANT_PARAMS_FILE);
  ASSERT_TRUE(p) << p.error;
  EXPECT_TRUE(same_values(*p, default_params()));
}

TEST(PlantParams, TransmissionRatioIsThePapers2_51RadPerMm) {
  EXPECT_NEAR(transmission_ratio_rad_per_m(default_params()) / 1000.0, 2.51, 0.005);
}

TEST(PlantParams, MotorPowerAtMaxSpeedWithinOneKilowattAtRatedContinuousTorque) {
  const PlantParams p = default_params();
  // Back-EMF at max speed must fit the DC link (linear modulation), and 1 kW is reached at
  // 2 N m, i.e. about 43 % of the torque at rated stall force.
  const double emf = p.motor.pm_flux_linkage_wb * p.motor.pole_pairs * p.motor.max_speed_rad_s;
  EXPECT_LT(emf, 0.5 * p.epu.dc_link_voltage_v * p.epu.efficiency);
  EXPECT_LE(2.0 * p.motor.max_speed_rad_s, 1000.0 + 1e-9);
}

TEST(PlantParams, UnknownKeyIsRejectedWithItsName) {
  std::string text = replace_once(slurp(PHM_PLANT_PARAMS_FILE), "\"pole_pairs\"", "\"pole_pair\"");
  const std::string path = write_temp("unknown.json", text);
  const auto p = load_params(path);
  EXPECT_FALSE(p) << "accepted an unknown key";
  EXPECT_NE(p.error.find("motor.pole_pair"), std::string::npos) << p.error;
}

TEST(PlantParams, MissingRationaleIsRejected) {
  std::string text = replace_once(slurp(PHM_PLANT_PARAMS_FILE), "\"rationale\": \"Copper.\"", "\"note\": \"x\"");
  const auto p = load_params(write_temp("norat.json", text));
  EXPECT_FALSE(p);
  EXPECT_NE(p.error.find("rationale"), std::string::npos) << p.error;
}

TEST(PlantParams, MalformedJsonAndMissingFileGiveClearErrors) {
  const auto broken = load_params(write_temp("bad.json", "{ \"epu\": "));
  EXPECT_FALSE(broken);
  EXPECT_NE(broken.error.find("JSON parse error"), std::string::npos) << broken.error;
  const auto missing = load_params("/nonexistent/plant.json");
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.error.find("/nonexistent/plant.json"), std::string::npos) << missing.error;
}

TEST(PlantParams, OutOfRangeValueIsRejected) {
  std::string text = replace_once(slurp(PHM_PLANT_PARAMS_FILE), "\"value\": 0.35,", "\"value\": -0.35,");
  const auto p = load_params(write_temp("neg.json", text));
  EXPECT_FALSE(p);
  EXPECT_NE(p.error.find("phase_resistance_ohm"), std::string::npos) << p.error;
}

}  // namespace
}  // namespace phm::plant
