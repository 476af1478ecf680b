// eval_report.hpp: what phm-eval writes: DIR/summary.json, DIR/predictions*.csv, DIR/lives/*.csv, the
// terminal table beside the paper's figures, and DIR/report.html with the figures drawn by gnuplot.
#pragma once

#include "eval_pipeline.hpp"
#include "eval_summary.hpp"

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace phm::eval {

// §4.1 feature study on the plant (tools/feature_analysis, phm_feature_analysis): accuracy and precision
// per feature, and the grid points for Fig. 5. Optional (--feature-study).
struct FeatureStudy {
  struct Row {
    std::string name;
    bool computable = false;
    double accuracy = kNaN, precision = kNaN, sensitivity = kNaN;
  };
  std::vector<Row> rows;
  std::vector<double> wf;             // per grid point
  std::vector<FeatureVector> values;  // per grid point
  std::string command;                // how it was produced
};

struct RunInfo {
  std::string command_line;
  std::uint64_t seed = 0;
  int jobs = 1;
  double wall_s = 0.0;
  double max_hours = 0.0;
  std::string scenarios;  // source
  std::size_t tests = 0;
  std::string bus_note;  // --bus comparison, when run
};

// The paper's published figures (De Martin et al. 2017, §4.1, §5.4, §6.2, §7).
struct PaperFigure {
  std::string label;
  double paper;      // in the unit of `unit`
  std::string unit;  // "%" or ""
};

// The header is exactly `dataset,t_pred_h,lambda,rul_true_h,rul_p05_h,rul_p50_h,rul_p95_h`; one row per
// prediction the prognostics service published for the faulty actuator; lambda and rul_true_h are
// "nan" when the life's end was not reached (--hours).
void write_predictions_csv(const std::filesystem::path& path, const std::vector<LifeResult>& lives, std::size_t c);
void write_life_csv(const std::filesystem::path& path, const LifeResult& life,
                    const std::vector<Configuration>& configs);
nlohmann::json summary_json(const std::vector<ConfigSummary>& summaries, const std::vector<LifeResult>& lives,
                            const std::optional<FeatureStudy>& study, const RunInfo& info);
// Our figures beside the paper's; `primary` is the configuration of the §4.1 selection (the default
// feature of the services), `paper_feature` f1 (the paper's choice).
void print_table(std::ostream& out, const std::vector<ConfigSummary>& summaries,
                 const std::optional<FeatureStudy>& study, const RunInfo& info);
// Writes DIR/plots/*.dat and figures.gp, runs gnuplot (if installed) and DIR/report.html. Returns a note
// per figure that could not be drawn.
std::vector<std::string> write_report(const std::filesystem::path& dir, const std::vector<LifeResult>& lives,
                                      const std::vector<Configuration>& configs,
                                      const std::vector<ConfigSummary>& summaries,
                                      const std::optional<FeatureStudy>& study, const RunInfo& info,
                                      const std::vector<LifeResult>& multi_fault_lives);

// CRA (Eq. 27) of the predictions up to each λ in `lambdas` (Fig. 14), from the metrics library.
std::vector<double> cra_versus_lambda(const LifeMetrics& m, const std::vector<double>& lambdas);

}  // namespace phm::eval
