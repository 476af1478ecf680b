// Configuration: typed defaults, validation with reasons, JSON parsing at the edge, exact round trip.
#include "phm/prognostics/prognoser_config.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace phm::prognostics {
namespace {

TEST(PrognoserConfig, DefaultsAreValidAndMatchTheDocumentation) {
  const PrognoserConfig c;
  EXPECT_FALSE(c.validate().has_value());
  EXPECT_EQ(c.window_size, 100u);
  EXPECT_EQ(c.filter.particle_count, 500);
  EXPECT_DOUBLE_EQ(c.hazard.lower, 24.0);
  EXPECT_DOUBLE_EQ(c.hazard.upper, 24.0);
}

TEST(PrognoserConfig, JsonRoundTripIsExact) {
  PrognoserConfig c;
  c.window_size = 30;
  c.filter.seed = 0xfedcba9876543210ULL;
  c.filter.level_noise_ratio = 0.1 + 0.2;  // not representable in short decimal
  c.filter.increment_noise_ratio = 1.3;
  c.hazard = HazardZone{20.0, 26.5};
  c.scale = FeatureScale::kLog;
  c.log_floor = 1e-9;
  const auto r = parse_prognoser_config(prognoser_config_to_json(c));
  ASSERT_TRUE(r.value.has_value()) << r.error;
  EXPECT_EQ(prognoser_config_to_json(*r.value), prognoser_config_to_json(c));
  EXPECT_EQ(r.value->filter.level_noise_ratio, c.filter.level_noise_ratio);
  EXPECT_EQ(r.value->filter.increment_noise_ratio, 1.3);
  EXPECT_EQ(r.value->filter.seed, c.filter.seed);
  EXPECT_EQ(r.value->scale, FeatureScale::kLog);
  EXPECT_EQ(r.value->log_floor, 1e-9);
  // In the log scale the hazard zone must lie above the floor.
  EXPECT_FALSE(parse_prognoser_config(nlohmann::json{{"feature_scale", "log"}, {"failure_threshold", 0.0}}).value);
  EXPECT_FALSE(parse_prognoser_config(nlohmann::json{{"feature_scale", "exp"}}).value);
}

TEST(PrognoserConfig, MissingKeysKeepDefaultsAndThresholdSetsBothBounds) {
  const auto r = parse_prognoser_config(nlohmann::json{{"failure_threshold", 18.5}});
  ASSERT_TRUE(r.value.has_value()) << r.error;
  EXPECT_DOUBLE_EQ(r.value->hazard.lower, 18.5);
  EXPECT_DOUBLE_EQ(r.value->hazard.upper, 18.5);
  EXPECT_EQ(r.value->window_size, 100u);
}

TEST(PrognoserConfig, RejectsUnknownKeysWrongTypesAndInvalidValuesWithAReason) {
  const auto error_of = [](const nlohmann::json& j) {
    const auto r = parse_prognoser_config(j);
    EXPECT_FALSE(r.value.has_value());
    return r.error;
  };
  EXPECT_NE(error_of({{"windw_size", 100}}).find("unknown key"), std::string::npos);
  EXPECT_NE(error_of({{"window_size", "100"}}).find("window_size"), std::string::npos);
  EXPECT_NE(error_of({{"window_size", -3}}).find("window_size"), std::string::npos);
  EXPECT_NE(error_of({{"min_fit_points", 200}}).find("min_fit_points"), std::string::npos);
  EXPECT_NE(error_of({{"hazard_lower", 30.0}, {"hazard_upper", 20.0}}).find("hazard"), std::string::npos);
  EXPECT_NE(error_of({{"failure_threshold", 20.0}, {"hazard_upper", 25.0}}).find("either"), std::string::npos);
  EXPECT_NE(error_of({{"ess_resample_fraction", 1.5}}).find("ess_resample_fraction"), std::string::npos);
  EXPECT_NE(error_of({{"increment_noise_ratio", -0.5}}).find("increment_noise_ratio"), std::string::npos);
  EXPECT_NE(error_of({{"prediction_step_h", 0.0}}).find("prediction_step_h"), std::string::npos);
  EXPECT_NE(error_of(nlohmann::json::array()).find("object"), std::string::npos);
}

}  // namespace
}  // namespace phm::prognostics
