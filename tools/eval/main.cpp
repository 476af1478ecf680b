// phm-eval: the paper's evaluation (§5.1 lives, §5.4 detection, §6.2 prognosis metrics) on our system.
//
//   phm-eval --out DIR [--datasets 20] [--seed 7] [--feature NAME] [--detector data|pf]
//            [--scenarios FILE|DIR] [--jobs N] [--hours H] [--progress] [--feature-study R]
//            [--config-dir DIR] [--anomaly-config F] [--pf-config F] [--prognostics-config F]
//            [--bus [--bin-dir DIR] [--bus-domain D]]
// Definitions of every figure: docs/eval.md. Exit codes: 0 ok, 1 runtime failure, 78 bad options.
#include "eval_bus.hpp"
#include "eval_pipeline.hpp"
#include "eval_report.hpp"
#include "eval_summary.hpp"
#include "feature_analysis.hpp"
#include "phm/common/service.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

namespace {

using namespace phm;
constexpr int kExitConfig = 78;

struct Options {
  int datasets = 20;
  std::uint64_t seed = 7;
  std::string out;
  std::vector<std::string> features;
  std::vector<std::string> detectors;
  std::vector<std::string> models;
  std::string scenarios;
  std::vector<std::string> kinds;
  std::string multi_fault;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double hours = 0.0;
  std::string plant = "reference";
  bool progress = false;
  int feature_study = 0;
  std::uint64_t feature_study_seed = 5;
  std::string config_dir = PHM_DEFAULT_CONFIG_DIR;
  std::string anomaly_config, pf_config, prognostics_config, feature_config;
  bool bus = false;
  std::string bin_dir;
  int bus_domain = 60;
  double bus_tolerance_wf = 0.0;
  std::string replay;  // a previous run's DIR: score its recorded lives instead of flying them
};

// DIR/records/*.json (or DIR/records/multi/*.json), sorted by file name.
std::vector<eval::LifeResult> read_records(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(dir)) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<eval::LifeResult> lives;
  for (const auto& f : files) lives.push_back(eval::read_life_record(f));
  return lives;
}

class ProgressBar {
 public:
  ProgressBar(eval::Progress& p, std::size_t lives, bool enabled) : p_(p), lives_(lives), enabled_(enabled) {
    if (enabled_) thread_ = std::thread([this] { loop(); });
  }
  ~ProgressBar() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    done_ = true;
    thread_.join();
    draw();
    std::fputc('\n', stderr);
  }

 private:
  void loop() {
    while (!done_) {
      draw();
      for (int i = 0; i < 5 && !done_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  void draw() {
    double f = 0.0;
    for (std::size_t i = 0; i < lives_; ++i) f += (*p_.life_fraction)[i].load();
    f = lives_ ? f / static_cast<double>(lives_) : 1.0;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const int width = 30, n = static_cast<int>(f * width);
    char eta[32] = "--";
    if (f > 0.02) std::snprintf(eta, sizeof eta, "%.0f s", el * (1.0 - f) / f);
    std::fprintf(stderr, "\r[%.*s%*s] %3.0f %%  lives %zu/%zu  tests %zu  %.0f s  ETA %s   ", n,
                 "##############################", width - n, "", 100.0 * f, p_.lives_done.load(), lives_,
                 p_.tests.load(), el, eta);
    std::fflush(stderr);
  }
  eval::Progress& p_;
  std::size_t lives_;
  bool enabled_;
  std::atomic<bool> done_{false};
  std::thread thread_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

std::optional<eval::FeatureStudy> feature_study(const Options& o) {
  if (o.feature_study <= 0) return std::nullopt;
  namespace fa = feature_analysis;
  fa::PlantSetup setup;
  fa::GridOptions g;
  g.replicates = o.feature_study;
  g.seed = o.feature_study_seed;
  g.jobs = o.jobs;
  std::fprintf(stderr, "phm-eval: §4.1 feature study, %d levels x %d tests ...\n", g.levels, g.replicates);
  const std::vector<fa::GridPoint> points = fa::run_grid(setup, g);
  eval::FeatureStudy s;
  for (const fa::FeatureMetrics& m : fa::evaluate(points)) {
    s.rows.push_back({m.name, m.computable, m.accuracy, m.precision, m.sensitivity});
  }
  for (const fa::GridPoint& p : points) {
    if (!p.ok) continue;
    s.wf.push_back(p.wf);
    eval::FeatureVector v{};
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = p.values[k];
    s.values.push_back(v);
  }
  s.command = "phm_feature_analysis run_grid: 15 levels of W_f in [0, 0.7] x " + std::to_string(g.replicates) +
              " tests, seed " + std::to_string(g.seed);
  return s;
}

int run(const Options& o, const std::string& command_line) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::path out(o.out);
  std::filesystem::create_directories(out / "lives");
  std::filesystem::create_directories(out / "scenarios");
  std::filesystem::create_directories(out / "config");
  std::filesystem::create_directories(out / "records" / "multi");
  const bool replay = !o.replay.empty();
  if (replay && o.bus) throw service::ConfigError("--replay scores recorded lives: it cannot be combined with --bus");
  if (replay && !o.multi_fault.empty()) {
    throw service::ConfigError("--replay scores the recorded §7 lives of its directory: do not give --multi-fault");
  }
  if (replay && !std::filesystem::is_directory(std::filesystem::path(o.replay) / "records")) {
    throw service::ConfigError("--replay: " + o.replay +
                               "/records is not a directory (a run of this version writes it)");
  }
  if (replay && std::filesystem::equivalent(std::filesystem::absolute(o.replay), std::filesystem::absolute(out))) {
    throw service::ConfigError("--replay DIR must not be the --out directory");
  }

  // Data sets.
  std::vector<eval::Dataset> datasets;
  try {
    if (!replay)
      datasets = o.scenarios.empty() ? eval::generate_datasets(o.datasets, o.seed)
                                     : eval::load_datasets(o.scenarios, o.datasets, o.kinds);
  } catch (const eval::DatasetError& e) {
    throw service::ConfigError(e.what());
  }
  for (const auto& d : datasets) {
    std::ofstream f(out / "scenarios" / (d.name + ".scn"));
    f << d.text;
  }

  // Configurations, primary first: the services' feature (deploy/config/anomaly.json) with the data-driven detector.
  const std::filesystem::path cd(o.config_dir);
  const nlohmann::json feature_file = eval::read_json_file(
      o.feature_config.empty() ? cd / "feature.json" : std::filesystem::path(o.feature_config));
  const nlohmann::json anomaly_file = eval::read_json_file(
      o.anomaly_config.empty() ? cd / "anomaly.json" : std::filesystem::path(o.anomaly_config));
  const nlohmann::json pf_file = eval::read_json_file(o.pf_config.empty() ? cd / "anomaly_pf_map.json"
                                                                          : std::filesystem::path(o.pf_config));
  const nlohmann::json prog_file = eval::read_json_file(
      o.prognostics_config.empty() ? cd / "prognostics.json" : std::filesystem::path(o.prognostics_config));
  std::vector<std::string> features = o.features;
  if (features.empty()) {
    features.push_back(anomaly_file.value("feature", std::string("fv")));
    if (features.front() != "f1") features.push_back("f1");  // the paper's choice, beside ours
  }
  std::vector<std::string> detectors = o.detectors.empty() ? std::vector<std::string>{"data", "pf"} : o.detectors;
  eval::PipelineOptions po;
  po.feature = service::config_from_json<feature::FeatureConfig>("phm-feature", feature_file);
  po.max_hours = o.hours;
  po.plant.plant_path = plant::parse_plant_path(o.plant);
  nlohmann::json skipped = nlohmann::json::array();
  // The prognostics file's model first, then the other one (scored side by side).
  std::vector<std::string> models = o.models;
  if (models.empty()) {
    models.push_back(prog_file.value("model", std::string("paper")));
    models.push_back(models.front() == "paper" ? "exposure" : "paper");
  }
  for (const auto& m : models) {
    for (const auto& d : detectors) {
      for (const auto& f : features) {
        try {
          po.configurations.push_back(
              eval::make_configuration_from(d == "pf" ? pf_file : anomaly_file, prog_file, f, d, m));
        } catch (const service::ConfigError& e) {
          if (!o.features.empty() && !o.detectors.empty() && !o.models.empty()) throw;  // the one asked for
          std::fprintf(stderr, "phm-eval: configuration %s/%s/%s skipped: %s\n", f.c_str(), d.c_str(), m.c_str(),
                       e.what());
          skipped.push_back({{"configuration", f + "/" + d + "/" + m}, {"reason", e.what()}});
        }
      }
    }
  }
  if (po.configurations.empty()) throw service::ConfigError("no runnable configuration");
  for (const auto& c : po.configurations) {
    const auto dir = out / "config" / c.stem();
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "anomaly.json") << c.anomaly_json.dump(2) << '\n';
    std::ofstream(dir / "prognostics.json") << c.prognostics_json.dump(2) << '\n';
  }

  const std::optional<eval::FeatureStudy> study = feature_study(o);

  if (replay) {
    std::fprintf(stderr, "phm-eval: replaying the lives recorded in %s, %zu configurations, %d jobs\n",
                 o.replay.c_str(), po.configurations.size(), o.jobs);
  } else {
    std::fprintf(stderr, "phm-eval: %zu lives, %zu configurations, %d jobs\n", datasets.size(),
                 po.configurations.size(), o.jobs);
  }
  eval::Progress progress;
  std::vector<std::atomic<double>> fractions(datasets.size());
  progress.life_fraction = &fractions;
  std::vector<eval::LifeResult> lives;
  {
    ProgressBar bar(progress, datasets.size(), o.progress || isatty(STDERR_FILENO));
    if (replay) {
      lives = read_records(std::filesystem::path(o.replay) / "records");
      if (lives.empty()) throw service::ConfigError("--replay: no life record in " + o.replay + "/records");
      eval::score_lives(lives, po, o.jobs);
      progress.lives_done = lives.size();
      for (auto& f : fractions) f = 1.0;
    } else {
      lives = eval::run_lives(datasets, po, o.jobs, &progress);
    }
  }
  for (const auto& l : lives) {
    if (!replay) eval::write_life_record(out / "records" / (l.dataset + ".json"), l);
    if (!l.error.empty()) std::fprintf(stderr, "phm-eval: life %s stopped: %s\n", l.dataset.c_str(), l.error.c_str());
    eval::write_life_csv(out / "lives" / (l.dataset + ".csv"), l, po.configurations);
  }

  // §7 multi-fault cases: detections on actuators with a second fault (magnets, transmission).
  std::vector<eval::Dataset> mf_sets;
  std::vector<eval::LifeResult> mf_lives;
  nlohmann::json mf_json = nlohmann::json::array();
  if (replay) {
    mf_lives = read_records(std::filesystem::path(o.replay) / "records" / "multi");
    eval::score_lives(mf_lives, po, o.jobs);
  } else if (!o.multi_fault.empty()) {
    try {
      mf_sets = eval::load_datasets(o.multi_fault, 0, {"multi"});
    } catch (const eval::DatasetError& e) {
      throw service::ConfigError(e.what());
    }
    std::fprintf(stderr, "phm-eval: %zu multi-fault lives (§7)\n", mf_sets.size());
    eval::Progress mp;
    std::vector<std::atomic<double>> mfr(mf_sets.size());
    mp.life_fraction = &mfr;
    {
      ProgressBar bar(mp, mf_sets.size(), o.progress || isatty(STDERR_FILENO));
      mf_lives = eval::run_lives(mf_sets, po, o.jobs, &mp);
    }
    for (const auto& l : mf_lives) eval::write_life_record(out / "records" / "multi" / (l.dataset + ".json"), l);
  }
  if (!mf_lives.empty()) {
    std::cout << "\n§7 multi-fault cases (first detection per actuator; true W_f of its windings at that test):\n";
    for (const auto& l : mf_lives) {
      eval::write_life_csv(out / "lives" / (l.dataset + ".csv"), l, po.configurations);
      for (std::size_t c = 0; c < po.configurations.size(); ++c) {
        for (int a = 0; a < 2; ++a) {
          const auto& x = l.outputs[c][a];
          mf_json.push_back(
              {{"dataset", l.dataset},
               {"configuration", po.configurations[c].name()},
               {"actuator", l.actuators[a]},
               {"winding_fault", l.winding_fault[a]},
               {"magnet_health", l.magnet_health[a]},
               {"detected", x.detection_test.has_value()},
               {"detection_h", x.detection_test ? nlohmann::json(x.detection_h) : nlohmann::json(nullptr)},
               {"wf_at_detection", x.detection_test ? nlohmann::json(x.wf_at_detection) : nlohmann::json(nullptr)},
               {"t_eol_h", std::isfinite(l.t_eol_h) ? nlohmann::json(l.t_eol_h) : nlohmann::json(nullptr)},
               {"error", l.error}});
          char line[256];
          std::snprintf(line, sizeof line, "  %-6s %-9s %-7s windings %-6s magnets %.2f: %s\n", l.dataset.c_str(),
                        po.configurations[c].name().c_str(), l.actuators[a].c_str(),
                        l.winding_fault[a] ? "fault" : "sound", l.magnet_health[a],
                        x.detection_test ? ("detected at " + std::to_string(x.detection_h).substr(0, 6) + " h, W_f " +
                                            std::to_string(x.wf_at_detection).substr(0, 6))
                                               .c_str()
                                         : "no detection");
          std::cout << line;
        }
      }
    }
  }

  eval::RunInfo info;
  info.command_line = command_line;
  info.seed = o.seed;
  info.jobs = o.jobs;
  info.max_hours = o.hours;
  info.scenarios = replay                ? "replay of the lives recorded in " + o.replay
                   : o.scenarios.empty() ? "generated from --seed " + std::to_string(o.seed)
                                         : o.scenarios;
  for (const auto& l : lives) info.tests += l.tests.size();
  eval::SummaryOptions so;
  so.eol_fault_ratio = po.eol_fault_ratio;
  std::vector<eval::ConfigSummary> summaries;
  for (std::size_t c = 0; c < po.configurations.size(); ++c) {
    summaries.push_back(eval::summarize(lives, c, po.configurations[c], so));
    const auto& cfg = po.configurations[c];
    eval::write_predictions_csv(out / ("predictions_" + cfg.stem() + ".csv"), lives, c);
  }
  eval::write_predictions_csv(out / "predictions.csv", lives, 0);
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  int rc = service::kExitOk;
  if (o.bus) {
    eval::BusOptions bo;
    bo.bin_dir = o.bin_dir.empty() ? std::filesystem::path(PHM_DEFAULT_BIN_DIR) : std::filesystem::path(o.bin_dir);
    bo.dds_config = PHM_DEFAULT_DDS_CONFIG;
    bo.domain = static_cast<std::uint32_t>(o.bus_domain);
    bo.max_hours = o.hours;
    bo.plant = o.plant;
    bo.feature_config = feature_file;
    const eval::BusComparison cmp = eval::run_bus_and_compare(datasets, po, lives, bo, out / "bus");
    info.bus_note = cmp.text;
    std::cerr << cmp.text;
    if (!cmp.ok) rc = service::kExitFailure;
  }

  nlohmann::json j = eval::summary_json(summaries, lives, study, info);
  j["skipped_configurations"] = skipped;
  if (!mf_json.empty()) j["multi_fault"] = mf_json;
  std::ofstream(out / "summary.json") << j.dump(2) << '\n';
  eval::print_table(std::cout, summaries, study, info);
  for (const auto& note : eval::write_report(out, lives, po.configurations, summaries, study, info, mf_lives)) {
    std::fprintf(stderr, "phm-eval: report: %s\n", note.c_str());
  }
  std::fprintf(stderr, "phm-eval: wrote %s/summary.json, predictions.csv, report.html\n", o.out.c_str());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"phm-eval: fly seeded lives through the services' libraries and score detection and prognosis"};
  app.add_option("--datasets", o.datasets, "number of lives (data sets)")->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "seed of the generated lives (not one of the tuning seeds 1, 2, 3: docs/eval.md)");
  app.add_option("--out", o.out, "output directory")->required();
  app.add_option("--feature", o.features, "feature(s) of detection and prognosis (default: the services' and f1)");
  app.add_option("--model", o.models, "prognostics model(s): paper, exposure (default: the file's, then the other)")
      ->check(CLI::IsMember({"paper", "exposure"}));
  app.add_option("--detector", o.detectors, "detector(s): data, pf (default: both)")
      ->check(CLI::IsMember({"data", "pf"}));
  app.add_option("--scenarios", o.scenarios, "scenario list file or directory of *.scn (default: generated)");
  app.add_option("--kind", o.kinds, "with a table of scenarios (index.tsv): only rows of this kind (single, multi)");
  app.add_option("--multi-fault", o.multi_fault, "§7: also run the 'multi' rows of this scenario table (index.tsv)");
  app.add_option("--jobs", o.jobs, "worker threads (results do not depend on it)")->check(CLI::PositiveNumber);
  app.add_option("--plant", o.plant,
                 "plant path: reference (SUNDIALS, Box-Muller noise), fast (exponential RK, ziggurat) or "
                 "fast-reference-noise (exponential RK, Box-Muller)")
      ->check(CLI::IsMember({"reference", "fast", "fast-reference-noise"}));
  app.add_option("--hours", o.hours, "stop every life after this many flight hours (0: at end of life)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--progress", o.progress, "progress bar on stderr even when it is not a terminal");
  app.add_option("--feature-study", o.feature_study, "§4.1 grid study with this many tests per W_f level (0: off)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--feature-study-seed", o.feature_study_seed, "seed of the §4.1 grid study");
  app.add_option("--config-dir", o.config_dir, "the services' configuration files (deploy/config)");
  app.add_option("--feature-config", o.feature_config, "phm-feature configuration (default: CONFIG_DIR/feature.json)");
  app.add_option("--anomaly-config", o.anomaly_config, "phm-anomaly configuration, data-driven");
  app.add_option("--pf-config", o.pf_config, "phm-anomaly configuration with the Eq. 19 maps, particle filter");
  app.add_option("--prognostics-config", o.prognostics_config, "phm-prognostics configuration");
  app.add_option("--replay", o.replay,
                 "score the lives recorded in a previous run's DIR/records (the flown part: plant, truth, features) "
                 "instead of flying them: for studying other detector and prognoser settings");
  app.add_flag("--bus", o.bus, "also run the data sets through the live processes on loopback and compare");
  app.add_option("--bin-dir", o.bin_dir, "where the service executables are (--bus)");
  app.add_option("--bus-domain", o.bus_domain, "first DDS domain id of --bus (one per life)")
      ->check(CLI::Range(0, 200));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return e.get_exit_code() == 0 ? rc : kExitConfig;
  }
  std::string cl = "phm-eval";
  for (int i = 1; i < argc; ++i) cl += std::string(" ") + argv[i];
  try {
    return run(o, cl);
  } catch (const service::ConfigError& e) {
    std::fprintf(stderr, "phm-eval: configuration error: %s\n", e.what());
    return kExitConfig;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "phm-eval: %s\n", e.what());
    return service::kExitFailure;
  }
}
