// Unit tests of the data sets and configurations of phm-eval (tools/eval/eval_pipeline.hpp).
#include "eval_pipeline.hpp"

#include <gtest/gtest.h>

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
  EXPECT_THROW(load_datasets(dir / "bad.txt", 0), ema_sim::ScenarioError);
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
  EXPECT_THROW(make_configuration(dir, "fv", "pf"), service::ConfigError);  // its Eq. 19 map is not monotone
}

}  // namespace
}  // namespace phm::eval
