// Unit tests of the data sets and configurations of phm-eval (tools/eval/eval_pipeline.hpp).
#include "eval_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace phm::eval {
namespace {

const std::filesystem::path kSource(PHM_SOURCE_DIR);

TEST(EvalDatasets, GeneratedLivesAreSeededParseableAndInTheStatedSpeedRange) {
  const std::vector<Dataset> a = generate_datasets(5, 7), b = generate_datasets(5, 7), c = generate_datasets(5, 8);
  ASSERT_EQ(a.size(), 5u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].text, b[i].text);
    EXPECT_NE(a[i].text, c[i].text);
    ASSERT_EQ(a[i].scenario.actuators.size(), 2u);
    EXPECT_TRUE(a[i].scenario.actuators[0].fault_phase.has_value());
    EXPECT_FALSE(a[i].scenario.actuators[1].fault_phase.has_value());
    EXPECT_GE(a[i].scenario.actuators[0].degradation_speed, 0.75);
    EXPECT_LE(a[i].scenario.actuators[0].degradation_speed, 1.5);
    EXPECT_EQ(a[i].sequencer_seed, a[i].scenario.seed);
  }
  EXPECT_NE(a[0].scenario.seed, a[1].scenario.seed);
}

TEST(EvalDatasets, ScenarioTableGivesFilesKindsAndHourLimits) {
  const auto dir = std::filesystem::temp_directory_path() / "phm_eval_table_test";
  std::filesystem::create_directories(dir);
  const std::string scn = "seed = 5\n[actuator ema_l1]\nfault_phase = a\n[actuator ema_l2]\nfault_phase = none\n";
  std::ofstream(dir / "x1.scn") << scn;
  std::ofstream(dir / "x2.scn") << scn;
  std::ofstream(dir / "index.tsv") << "# comment\nfile\tkind\thours_limit\nx1.scn\tsingle\t0\nx2.scn\tmulti\t450\n";
  const auto all = load_datasets(dir / "index.tsv", 0);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].name, "x1");
  EXPECT_EQ(all[1].hours_limit, 450.0);
  const auto multi = load_datasets(dir / "index.tsv", 0, {"multi"});
  ASSERT_EQ(multi.size(), 1u);
  EXPECT_EQ(multi[0].name, "x2");
  EXPECT_EQ(hours_limit(multi[0], 0.0), 450.0);
  EXPECT_EQ(hours_limit(multi[0], 100.0), 100.0);
  EXPECT_EQ(hours_limit(all[0], 0.0), 0.0);
  // A plain list and a directory.
  std::ofstream(dir / "list.txt") << "x2.scn  # second\nx1.scn\n";
  const auto list = load_datasets(dir / "list.txt", 1);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].name, "x2");
  EXPECT_EQ(load_datasets(dir, 0).size(), 2u);
  std::ofstream(dir / "bad.txt") << "missing.scn\n";
  EXPECT_THROW(load_datasets(dir / "bad.txt", 0), DatasetError);
  std::filesystem::remove_all(dir);
}

TEST(EvalDatasets, TheFleetScenariosLoad) {
  const auto single = load_datasets(kSource / "deploy/scenarios/index.tsv", 0, {"single"});
  EXPECT_EQ(single.size(), 20u);
}

TEST(EvalConfiguration, TheServicesConfigurationsAreUsedAndRefusalsExplained) {
  const auto dir = kSource / "deploy/config";
  const Configuration fv = make_configuration(dir, "fv", "data");
  EXPECT_EQ(fv.anomaly.feature, "fv");
  EXPECT_EQ(fv.prognostics.feature, "fv");
  EXPECT_EQ(fv.anomaly.detector.kind, anomaly::DetectorKind::kDataDriven);
  const Configuration f1 = make_configuration(dir, "f1", "pf");
  EXPECT_EQ(f1.anomaly.detector.kind, anomaly::DetectorKind::kParticleFilter);
  EXPECT_FALSE(f1.prognostics_json.contains("threshold")) << "f1 takes the service's per-feature default threshold";
  EXPECT_NE(f1.prognostics.prognoser.hazard.upper, fv.prognostics.prognoser.hazard.upper);
  // fv's scale settings (log, its health map) stay with fv; f1 is prognosed in its own, linear scale.
  EXPECT_EQ(fv.prognostics.prognoser.scale, prognostics::FeatureScale::kLog);
  EXPECT_FALSE(fv.prognostics.prognoser.health_map.empty());
  EXPECT_EQ(f1.prognostics.prognoser.scale, prognostics::FeatureScale::kLinear);
  EXPECT_TRUE(f1.prognostics.prognoser.health_map.empty());
  // The deployed model (exposure) is fv's; f1 falls back to the paper's, which needs no health map.
  EXPECT_EQ(fv.prognostics.model, prognostics::ModelKind::kExposure);
  EXPECT_EQ(f1.prognostics.model, prognostics::ModelKind::kPaper);
  EXPECT_THROW(make_configuration(dir, "fv", "pf"), service::ConfigError);  // its Eq. 19 map is not monotone
}

}  // namespace
}  // namespace phm::eval

namespace phm::eval {
namespace {

TEST(EvalRecords, ALifeRecordReadsBackBitForBitAndMalformedOnesAreRefused) {
  LifeResult life;
  life.dataset = "rec";
  life.actuators = {"ema_l1", "ema_l2"};
  life.winding_fault = {true, false};
  life.magnet_health = {1.0, 0.7};
  life.t_eol_h = 0.1 + 0.2;  // not a short decimal
  life.final_hours = 312.5;
  life.plant_failures = 1;
  life.first_plant_error = "test 3: \"quoted\"";
  for (std::uint64_t i = 1; i <= 3; ++i) {
    TestRecord t;
    t.test_id = i;
    t.flight_hours = std::nextafter(1.0 / 3.0 * static_cast<double>(i), 10.0);
    t.monitored = static_cast<int>(i % 2);
    t.post_flight = i == 2;
    t.wf_true = {1e-4 * std::exp(0.1 * static_cast<double>(i)), 0.0};
    t.plant_ok = i != 3;
    t.feature_ok = i == 1;
    for (std::size_t k = 0; k < kFeatureCount; ++k) t.features[k] = i == 1 ? std::ldexp(1.0 + 1e-15 * k, -30) : kNaN;
    t.ambient_c = i == 2 ? kNaN : -0.1 * static_cast<double>(i) / 3.0;
    for (std::uint32_t s = 0; s < i; ++s) {
      t.segments.push_back(
          ema_sim::SegmentInput{0.1 + 1.0 / 3.0 * s, -40.0 / 3.0, -54.0 + 1e-13 * s, 0.35 / 3.0, 7 + s});
    }
    life.tests.push_back(t);
  }
  const auto dir = std::filesystem::temp_directory_path() / "phm_eval_record_test";
  std::filesystem::create_directories(dir);
  write_life_record(dir / "rec.json", life);
  const LifeResult back = read_life_record(dir / "rec.json");
  EXPECT_EQ(back.dataset, life.dataset);
  EXPECT_EQ(back.actuators, life.actuators);
  EXPECT_EQ(back.winding_fault, life.winding_fault);
  EXPECT_EQ(back.magnet_health, life.magnet_health);
  EXPECT_EQ(back.t_eol_h, life.t_eol_h);
  EXPECT_EQ(back.final_hours, life.final_hours);
  EXPECT_EQ(back.plant_failures, life.plant_failures);
  EXPECT_EQ(back.first_plant_error, life.first_plant_error);
  ASSERT_EQ(back.tests.size(), life.tests.size());
  for (std::size_t i = 0; i < life.tests.size(); ++i) {
    const TestRecord &a = life.tests[i], &b = back.tests[i];
    EXPECT_EQ(a.test_id, b.test_id);
    EXPECT_EQ(a.flight_hours, b.flight_hours);
    EXPECT_EQ(a.monitored, b.monitored);
    EXPECT_EQ(a.post_flight, b.post_flight);
    EXPECT_EQ(a.wf_true, b.wf_true);
    EXPECT_EQ(a.plant_ok, b.plant_ok);
    EXPECT_EQ(a.feature_ok, b.feature_ok);
    EXPECT_EQ(std::isnan(a.ambient_c), std::isnan(b.ambient_c));
    if (!std::isnan(a.ambient_c)) {
      EXPECT_EQ(a.ambient_c, b.ambient_c);
    }
    ASSERT_EQ(a.segments.size(), b.segments.size());
    for (std::size_t s = 0; s < a.segments.size(); ++s) {
      EXPECT_EQ(a.segments[s].duration_h, b.segments[s].duration_h);
      EXPECT_EQ(a.segments[s].ambient_start_c, b.segments[s].ambient_start_c);
      EXPECT_EQ(a.segments[s].ambient_end_c, b.segments[s].ambient_end_c);
      EXPECT_EQ(a.segments[s].load_fraction, b.segments[s].load_fraction);
      EXPECT_EQ(a.segments[s].mission, b.segments[s].mission);
    }
    for (std::size_t k = 0; k < kFeatureCount; ++k) {
      if (std::isnan(a.features[k])) {
        EXPECT_TRUE(std::isnan(b.features[k]));
      } else {
        EXPECT_EQ(a.features[k], b.features[k]);
      }
    }
  }
  { std::ofstream(dir / "bad.json") << R"({"format":"phm.eval.life/0"})"; }
  EXPECT_THROW(read_life_record(dir / "bad.json"), std::runtime_error);
  { std::ofstream(dir / "cut.json") << R"({"format":"phm.eval.life/2","features":)"; }
  EXPECT_THROW(read_life_record(dir / "cut.json"), std::runtime_error);
  EXPECT_THROW(read_life_record(dir / "missing.json"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace phm::eval
