// End-to-end test of phm-eval: two short lives flown in-process through the services' libraries.
// The output files have their documented form, the figures are consistent with the per-life records,
// and the results do not depend on --jobs. The Bus test runs --bus on the same two lives (to their end of
// life) and requires every truth, anomaly status and RUL estimate of the live processes to be the same.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

const std::filesystem::path kData = std::filesystem::path(PHM_SOURCE_DIR) / "tests/eval/data";

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

int run_eval(const std::filesystem::path& out, const std::string& extra) {
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(PHM_EVAL_EXE) + " --scenarios " + kData.string() + " --anomaly-config " +
                          (kData / "anomaly_short.json").string() + " --prognostics-config " +
                          (kData / "prognostics_short.json").string() + " --feature fv --detector data --out " +
                          out.string() + " " + extra + " > " + out.string() + ".log 2>&1";
  return std::system(cmd.c_str());
}

TEST(EvalEndToEnd, TwoShortLivesGiveTheDocumentedOutputsIndependentOfJobs) {
  const std::filesystem::path work(PHM_TEST_WORK_DIR);
  const auto a = work / "e2e_jobs2", b = work / "e2e_jobs1";
  ASSERT_EQ(run_eval(a, "--jobs 2"), 0) << read(a.string() + ".log");
  ASSERT_EQ(run_eval(b, "--jobs 1"), 0) << read(b.string() + ".log");

  const std::string pred = read(a / "predictions.csv");
  ASSERT_EQ(pred.substr(0, pred.find('\n')), "dataset,t_pred_h,lambda,rul_true_h,rul_p05_h,rul_p50_h,rul_p95_h");
  EXPECT_EQ(pred, read(b / "predictions.csv"));
  EXPECT_EQ(read(a / "lives/short_a.csv"), read(b / "lives/short_a.csv"));

  const nlohmann::json s = nlohmann::json::parse(read(a / "summary.json"));
  ASSERT_EQ(s.at("lives").size(), 2u);
  for (const auto& l : s.at("lives")) {
    EXPECT_EQ(l.at("plant_failures"), 0);
    EXPECT_TRUE(l.at("t_eol_h").is_number()) << "the short lives reach W_f = 0.6";
  }
  const auto& c = s.at("configurations").at(0);
  EXPECT_EQ(c.at("configuration"), "fv/data");
  EXPECT_EQ(c.at("faulty_series"), 2);
  EXPECT_EQ(c.at("healthy_series"), 2);
  // Every faulty series is classified exactly once.
  const auto& d = c.at("detections");
  EXPECT_EQ(d.at("timely").get<int>() + d.at("late").get<int>() + d.at("missed").get<int>() +
                d.at("false_early").get<int>(),
            2);
  // The per-life records and the rows of predictions.csv agree.
  std::size_t rows = 0;
  for (char ch : pred) rows += ch == '\n';
  std::size_t predictions = 0;
  for (const auto& m : c.at("per_life")) predictions += m.at("predictions").get<std::size_t>();
  EXPECT_EQ(rows - 1, predictions);
  EXPECT_GT(predictions, 0u) << "the prognosis must have started on the short lives";
  // Mean RA is the mean of the per-life values.
  double sum = 0.0;
  int n = 0;
  for (const auto& m : c.at("per_life")) {
    if (m.at("scored").get<bool>()) {
      sum += m.at("mean_ra").get<double>();
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_NEAR(c.at("mean_ra").get<double>(), sum / n, 1e-12);
  EXPECT_TRUE(std::filesystem::exists(a / "report.html"));
  EXPECT_NE(read(a / "report.html").find("Fig. 13"), std::string::npos);

  // --replay scores the recorded lives again without the plant: the same outputs, for any --jobs.
  const auto r = work / "e2e_replay";
  ASSERT_EQ(run_eval(r, "--jobs 2 --replay " + a.string()), 0) << read(r.string() + ".log");
  EXPECT_EQ(read(r / "predictions.csv"), pred);
  EXPECT_EQ(read(r / "lives/short_a.csv"), read(a / "lives/short_a.csv"));
  EXPECT_EQ(read(r / "lives/short_b.csv"), read(a / "lives/short_b.csv"));
  const nlohmann::json rs = nlohmann::json::parse(read(r / "summary.json"));
  EXPECT_EQ(rs.at("configurations"), s.at("configurations"));
  // A replay cannot be its own output, nor run the bus.
  EXPECT_NE(run_eval(work / "e2e_replay_bus", "--bus --replay " + a.string()), 0);
}

// phm-eval --bus on the two lives: the live processes' statuses and estimates are the in-process run's.
void expect_bus_same(const std::string& name, const std::string& extra, const char* default_domain) {
  const std::filesystem::path work(PHM_TEST_WORK_DIR);
  const auto out = work / name;
  const char* dom = std::getenv("PHM_TEST_DOMAIN");
  const int rc = run_eval(out, extra + " --jobs 2 --bus --bus-domain " + (dom ? dom : default_domain));
  const std::string log = read(out.string() + ".log");
  ASSERT_EQ(rc, 0) << log;
  const nlohmann::json s = nlohmann::json::parse(read(out / "summary.json"));
  ASSERT_TRUE(s.contains("bus"));
  EXPECT_NE(s.at("bus").get<std::string>().find("SAME"), std::string::npos) << s.at("bus");
  EXPECT_EQ(s.at("bus").get<std::string>().find("NOT THE SAME"), std::string::npos) << s.at("bus");
  // The comparison covered detections and RUL estimates, not only the healthy start of the lives.
  EXPECT_GT(s.at("configurations").at(0).at("predictions").get<std::size_t>(), 0u);
}

TEST(EvalBus, TheLiveProcessesPublishWhatTheInProcessRunComputes) { expect_bus_same("e2e_bus", "", "60"); }

// The fast plant path (phm-eval --plant fast, phm-ema-sim --plant fast): the live processes, each
// one co-simulation side on the fast path, still publish bit for bit what the in-process run computes.
TEST(EvalBus, TheFastPlantOnTheBusIsTheInProcessFastPlant) { expect_bus_same("e2e_bus_fast", "--plant fast", "190"); }

}  // namespace
