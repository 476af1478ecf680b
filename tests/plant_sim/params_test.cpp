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
  const PlantParams p = load_params(PHM_PLANT_PARAMS_FILE);
  EXPECT_TRUE(same_values(p, default_params()));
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
  try {
    load_params(path);
    FAIL() << "accepted an unknown key";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("motor.pole_pair"), std::string::npos) << e.what();
  }
}

TEST(PlantParams, MissingRationaleIsRejected) {
  std::string text = replace_once(slurp(PHM_PLANT_PARAMS_FILE), "\"rationale\": \"Copper.\"", "\"note\": \"x\"");
  EXPECT_THROW(load_params(write_temp("norat.json", text)), std::runtime_error);
}

TEST(PlantParams, MalformedJsonAndMissingFileGiveClearErrors) {
  EXPECT_THROW(load_params(write_temp("bad.json", "{ \"epu\": ")), std::runtime_error);
  try {
    load_params("/nonexistent/plant.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/plant.json"), std::string::npos);
  }
}

TEST(PlantParams, OutOfRangeValueIsRejected) {
  std::string text = replace_once(slurp(PHM_PLANT_PARAMS_FILE), "\"value\": 0.35,", "\"value\": -0.35,");
  try {
    load_params(write_temp("neg.json", text));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("phase_resistance_ohm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace phm::plant
