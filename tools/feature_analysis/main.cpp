// phm-feature-analysis: offline feature selection (paper §4.1), the Eq. 19 map fit (§5.3) and the
// detectors' error rates on plant-model series (§5), for people (issue 5). See feature_analysis.hpp
// for the definitions and docs/services/feature.md, docs/services/anomaly.md for measured figures.
//
//   phm-feature-analysis [--levels 15] [--wf-max 0.7] [--seeds 20] [--seed 1] [--jobs 2]
//                        [--fault-model inter-turn|eq5] [--inverter averaged|switching] [--phase 0]
//                        [--params FILE] [--csv FILE] [--json FILE] [--min-accuracy 0.9]
//                        [--fit-map FEATURE... --map-out FILE] [--from-csv FILE]
//   phm-feature-analysis --detector-study --map-in FILE [--study-seed S] [--degrading 6]
//                        [--healthy 4] [--healthy-length 250] [--life-min 200] [--life-max 260]
//                        [--study-features f1,neg_seq_ratio]
// Exit codes: 0 ok, 1 runtime failure, 78 bad options.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "feature_analysis.hpp"
#include "phm/plant_sim/params.hpp"

namespace fa = phm::feature_analysis;

namespace {

constexpr int kExitConfig = 78;

struct Options {
  fa::GridOptions grid;
  fa::DetectorStudyOptions study;
  std::string fault_model = "inter-turn";
  std::string inverter = "averaged";
  int phase = 0;
  std::string params_file;
  std::string csv, json;
  double min_accuracy = 0.9;
  std::vector<std::string> fit_features;
  std::string map_out, map_in;
  bool detector_study = false;
  std::vector<std::string> study_features;
  std::string from_csv;
};

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json map_json(const phm::anomaly::CubicMap& m) { return {{"a", m.a}, {"b", m.b}, {"c", m.c}, {"d", m.d}}; }

std::string setup_text(const Options& o) {
  std::ostringstream s;
  s << "fault model " << o.fault_model << ", inverter " << o.inverter << ", faulted phase "
    << "abc"[o.phase];
  return s.str();
}

// Reads a --csv file back (wf,seed,<kFeatureNames...>): re-analysis without re-simulation.
std::vector<fa::GridPoint> read_points_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  std::string want = "wf,seed";
  for (auto name : phm::feature::kFeatureNames) want += "," + std::string(name);
  if (line != want) throw std::runtime_error(path + ": header is not '" + want + "'");
  std::vector<fa::GridPoint> points;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream row(line);
    std::string cell;
    fa::GridPoint p;
    std::getline(row, cell, ',');
    p.wf = std::stod(cell);
    std::getline(row, cell, ',');
    p.test_seed = std::stoull(cell);
    for (double& v : p.values) {
      if (!std::getline(row, cell, ',')) throw std::runtime_error(path + ": short row '" + line + "'");
      v = std::strtod(cell.c_str(), nullptr);  // "nan" reads as NaN
    }
    p.ok = true;
    points.push_back(p);
  }
  return points;
}

int run_grid_study(const Options& o, const fa::PlantSetup& setup) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<fa::GridPoint> points = o.from_csv.empty() ? fa::run_grid(setup, o.grid)
                                                               : read_points_csv(o.from_csv);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::size_t failed = 0;
  for (const fa::GridPoint& p : points) {
    if (!p.ok) {
      ++failed;
      std::fprintf(stderr, "phm-feature-analysis: run W_f %.3f seed %llu failed: %s\n", p.wf,
                   static_cast<unsigned long long>(p.test_seed), p.error.c_str());
    }
  }
  const std::vector<fa::FeatureMetrics> metrics = fa::evaluate(points);
  const fa::Selection sel = fa::select_feature(metrics, o.min_accuracy, false);
  const fa::Selection sel_current = fa::select_feature(metrics, o.min_accuracy, true);

  std::printf(
      "# phm-feature-analysis: %d levels W_f 0..%.2f x %d tests (seed %llu), %s; %zu runs, %zu failed, "
      "%.1f s wall on %d thread(s)\n",
      o.grid.levels, o.grid.wf_max, o.grid.replicates, static_cast<unsigned long long>(o.grid.seed),
      setup_text(o).c_str(), points.size(), failed, wall_s, o.grid.jobs);
  std::printf("%-14s %9s %11s %12s %12s %12s %12s %9s %5s\n", "feature", "accuracy", "precision%", "sensitivity",
              "healthy", "healthy_std", "at_0.6", "ratio", "NaN");
  for (const fa::FeatureMetrics& m : metrics) {
    if (!m.computable) {
      std::printf("%-14s NaN in %zu of %zu runs: not a candidate\n", m.name.c_str(), m.nan_runs, m.nan_runs + m.points);
      continue;
    }
    std::printf("%-14s %9.4f %11.3f %12.4g %12.5g %12.4g %12.5g %9.4g %5zu%s\n", m.name.c_str(), m.accuracy,
                100.0 * m.precision, m.sensitivity, m.healthy_mean, m.healthy_std, m.mean_at_06, m.ratio_06, m.nan_runs,
                (m.at_01_from_fit || m.at_06_from_fit) ? "  (0.1/0.6 from the cubic)" : "");
  }
  std::printf("# selected: %s: %s\n", sel.feature.c_str(), sel.reason.c_str());
  std::printf("# selected without voltage sensors: %s: %s\n", sel_current.feature.c_str(), sel_current.reason.c_str());

  if (!o.csv.empty() && o.from_csv.empty()) {
    std::ofstream out(o.csv);
    if (!out) throw std::runtime_error(o.csv + ": cannot open");
    out << "wf,seed";
    for (auto name : phm::feature::kFeatureNames) out << ',' << name;
    out << '\n';
    char buf[64];
    for (const fa::GridPoint& p : points) {
      if (!p.ok) continue;
      std::snprintf(buf, sizeof buf, "%.6g,%llu", p.wf, static_cast<unsigned long long>(p.test_seed));
      out << buf;
      for (double v : p.values) {
        std::snprintf(buf, sizeof buf, ",%.9g", v);
        out << buf;
      }
      out << '\n';
    }
    if (!out) throw std::runtime_error(o.csv + ": write failed");
  }

  if (!o.json.empty()) {
    nlohmann::json j;
    j["command"] = "grid";
    j["grid"] = {{"levels", o.grid.levels}, {"wf_max", o.grid.wf_max}, {"replicates", o.grid.replicates},
                 {"seed", o.grid.seed},     {"jobs", o.grid.jobs},     {"runs", points.size()},
                 {"failed", failed},        {"wall_s", wall_s}};
    j["plant"] = {{"fault_model", o.fault_model}, {"inverter", o.inverter}, {"faulted_phase", o.phase}};
    j["selection_rule"] = "among the features finite in at least 95 % of the runs with |accuracy| >= " +
                          std::to_string(o.min_accuracy) +
                          ", the largest |sensitivity|; if none qualifies, the largest |accuracy|";
    j["selected"] = {{"feature", sel.feature}, {"reason", sel.reason}};
    j["selected_current_only"] = {{"feature", sel_current.feature}, {"reason", sel_current.reason}};
    for (const fa::FeatureMetrics& m : metrics) {
      j["features"][m.name] = {{"computable", m.computable},
                               {"needs_voltage_sensors", fa::needs_voltage_sensors(m.name)},
                               {"points", m.points},
                               {"nan_runs", m.nan_runs},
                               {"accuracy", num(m.accuracy)},
                               {"precision", num(m.precision)},
                               {"sensitivity", num(m.sensitivity)},
                               {"healthy_mean", num(m.healthy_mean)},
                               {"healthy_std", num(m.healthy_std)},
                               {"mean_at_0_1", num(m.mean_at_01)},
                               {"mean_at_0_6", num(m.mean_at_06)},
                               {"ratio_0_6", num(m.ratio_06)},
                               {"cubic_in_Wf", {num(m.fit.c[0]), num(m.fit.c[1]), num(m.fit.c[2]), num(m.fit.c[3])}}};
    }
    std::ofstream out(o.json);
    if (!out) throw std::runtime_error(o.json + ": cannot open");
    out << j.dump(2) << '\n';
  }

  if (!o.fit_features.empty()) {
    nlohmann::json maps = nlohmann::json::object();
    for (const std::string& f : o.fit_features) {
      const auto fit = fa::fit_eq19_map(points, f);
      if (!fit) throw std::runtime_error("Eq. 19 fit of " + f + ": " + fit.error);
      const phm::anomaly::CubicMap& m = *fit.value;
      const bool monotone = phm::anomaly::is_strictly_monotone(m, 1.0 - o.grid.wf_max, 1.0);
      std::printf(
          "# Eq. 19 map of %s (w_f = 1 - W_f): a %.9g  b %.9g  c %.9g  d %.9g; map(1) %.6g, map(0.4) %.6g; "
          "strictly monotone on [%.2f, 1]: %s\n",
          f.c_str(), m.a, m.b, m.c, m.d, m(1.0), m(0.4), 1.0 - o.grid.wf_max, monotone ? "yes" : "NO");
      maps[f] = map_json(m);
      maps[f]["monotone"] = monotone;
    }
    if (!o.map_out.empty()) {
      // A phm-anomaly configuration: the particle-filter detector on the first fitted feature whose map
      // is strictly monotone (the filter rejects any other); "maps" holds every fitted feature, "fit"
      // how they were obtained.
      std::string first;
      for (const std::string& f : o.fit_features) {
        if (first.empty() && maps[f]["monotone"].get<bool>()) first = f;
      }
      if (first.empty()) throw std::runtime_error("no fitted map is strictly monotone: no detector configuration");
      nlohmann::json j;
      j["feature"] = first;
      nlohmann::json det = {{"kind", "pf"}, {"map", map_json(*fa::fit_eq19_map(points, first).value)}};
      j["detector"] = det;
      j["maps"] = maps;
      j["fit"] = {{"tool", "phm-feature-analysis"},  {"variable", "w_f = 1 - W_f (CubicMap::operator())"},
                  {"levels", o.grid.levels},         {"wf_max", o.grid.wf_max},
                  {"replicates", o.grid.replicates}, {"seed", o.grid.seed},
                  {"fault_model", o.fault_model},    {"inverter", o.inverter},
                  {"faulted_phase", o.phase},        {"runs", points.size() - failed}};
      std::ofstream out(o.map_out);
      if (!out) throw std::runtime_error(o.map_out + ": cannot open");
      out << j.dump(2) << '\n';
    }
  }
  return failed == 0 ? 0 : 1;
}

int run_detector_study(const Options& o, const fa::PlantSetup& setup) {
  std::ifstream in(o.map_in);
  if (!in) throw std::runtime_error(o.map_in + ": cannot open");
  const nlohmann::json maps_doc = nlohmann::json::parse(in);
  std::vector<std::string> features = o.study_features;
  if (features.empty()) {
    features.push_back("f1");
    const std::string sel = maps_doc.at("feature").get<std::string>();
    if (sel != "f1") features.push_back(sel);
  }
  std::vector<fa::DetectorSpec> specs;
  std::vector<std::string> skipped;
  std::vector<std::string> unique;
  for (const std::string& f : features) {
    if (std::find(unique.begin(), unique.end(), f) == unique.end()) unique.push_back(f);
  }
  for (const std::string& f : unique) {
    if (!maps_doc.at("maps").contains(f)) throw std::runtime_error(o.map_in + " holds no map of " + f);
    const nlohmann::json& mj = maps_doc.at("maps").at(f);
    const phm::anomaly::CubicMap map{mj.at("a").get<double>(), mj.at("b").get<double>(), mj.at("c").get<double>(),
                                     mj.at("d").get<double>()};
    // The map says on which side a fault moves the feature: a feature rising with W_f falls with w_f.
    const bool rises = map(0.4) > map(1.0);
    phm::anomaly::DetectorConfig data;  // defaults of docs/services/anomaly.md
    data.kind = phm::anomaly::DetectorKind::kDataDriven;
    data.tail = rises ? phm::anomaly::Tail::kUpper : phm::anomaly::Tail::kLower;
    phm::anomaly::DetectorConfig pf;
    pf.kind = phm::anomaly::DetectorKind::kParticleFilter;
    pf.map = map;
    specs.push_back({f, data});
    // The filter needs a map that names one W_f per feature value (validate() rejects it otherwise).
    if (phm::anomaly::is_strictly_monotone(map, 1.0 - pf.max_fault_ratio, 1.0)) {
      specs.push_back({f, pf});
    } else {
      skipped.push_back(f);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<fa::SeriesData> series = fa::build_series(setup, o.study);
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::size_t tests = 0, failed = 0, deg_checks = 0;
  for (const fa::SeriesData& s : series) {
    tests += s.values.size();
    failed += s.failed_runs;
    if (s.degrading) deg_checks += s.values.size();
  }
  const std::vector<fa::DetectorRates> rates = fa::score_detectors(series, o.study, specs);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "# detector study (seed %llu): %d degrading series (W_f from %.0e by Eq. 7, %zu checks, life %d..%d "
      "checks to W_f %.2f), %d healthy series x %d checks; %zu plant tests, %zu failed; %s; %.1f s wall "
      "(%.1f s plant) on %d thread(s)\n",
      static_cast<unsigned long long>(o.study.seed), o.study.degrading_series, o.study.wf_initial, deg_checks,
      o.study.life_checks_min, o.study.life_checks_max, o.study.wf_missed, o.study.healthy_series,
      o.study.healthy_length, tests, failed, setup_text(o).c_str(), wall_s, sim_s, o.study.jobs);
  std::printf("%-14s %-5s %9s %10s %11s %8s %8s %10s %10s\n", "feature", "det", "decisions", "type1/dec", "series_FA",
              "early", "type2", "mean_Wf", "mean_h");
  for (const std::string& f : skipped) {
    std::printf("# pf on %s not run: its Eq. 19 map is not strictly monotone on w_f [%.2f, 1]\n", f.c_str(),
                1.0 - phm::anomaly::DetectorConfig{}.max_fault_ratio);
  }
  for (const fa::DetectorRates& r : rates) {
    std::printf("%-14s %-5s %9zu %10.4f %11.3f %8.3f %8.3f %10.4f %10.1f\n", r.feature.c_str(), r.detector.c_str(),
                r.decisions, r.per_decision_type1, r.per_series_false_alarm, r.early, r.type2, r.mean_wf_at_detection,
                r.mean_flight_hours_at_detection);
  }
  if (!o.json.empty()) {
    nlohmann::json j;
    j["command"] = "detector-study";
    j["study"] = {{"seed", o.study.seed},
                  {"degrading_series", o.study.degrading_series},
                  {"healthy_series", o.study.healthy_series},
                  {"healthy_length", o.study.healthy_length},
                  {"wf_initial", o.study.wf_initial},
                  {"wf_missed", o.study.wf_missed},
                  {"wf_early", o.study.wf_early},
                  {"life_checks", {o.study.life_checks_min, o.study.life_checks_max}},
                  {"plant_tests", tests},
                  {"failed", failed},
                  {"wall_s", wall_s},
                  {"map_in", o.map_in}};
    j["pf_not_run_non_monotone_map"] = skipped;
    for (const fa::DetectorRates& r : rates) {
      j["rates"].push_back({{"feature", r.feature},
                            {"detector", r.detector},
                            {"decisions", r.decisions},
                            {"per_decision_type1", num(r.per_decision_type1)},
                            {"per_series_false_alarm", num(r.per_series_false_alarm)},
                            {"early", num(r.early)},
                            {"type2", num(r.type2)},
                            {"mean_wf_at_detection", num(r.mean_wf_at_detection)},
                            {"mean_flight_hours_at_detection", num(r.mean_flight_hours_at_detection)},
                            {"timely", r.timely}});
    }
    std::ofstream out(o.json);
    if (!out) throw std::runtime_error(o.json + ": cannot open");
    out << j.dump(2) << '\n';
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "phm-feature-analysis: per-feature accuracy, precision and sensitivity over W_f 0..0.7 on the "
      "plant model (§4.1), the Eq. 19 map fit, and the detectors' error rates on plant series (§5)"};
  app.add_option("--levels", o.grid.levels, "number of W_f levels from 0 to --wf-max")->check(CLI::Range(2, 1000));
  app.add_option("--wf-max", o.grid.wf_max, "largest fault ratio")->check(CLI::Range(0.01, 0.95));
  app.add_option("--seeds", o.grid.replicates, "tests per level (each with its own seed)")
      ->check(CLI::Range(2, 100000));
  app.add_option("--seed", o.grid.seed, "grid seed: test seeds derive from it");
  app.add_option("--jobs", o.grid.jobs, "worker threads")->check(CLI::Range(1, 256));
  app.add_option("--fault-model", o.fault_model, "inter-turn | eq5")->check(CLI::IsMember({"inter-turn", "eq5"}));
  app.add_option("--inverter", o.inverter, "averaged | switching")->check(CLI::IsMember({"averaged", "switching"}));
  app.add_option("--phase", o.phase, "faulted phase 0 (a), 1 (b), 2 (c)")->check(CLI::Range(0, 2));
  app.add_option("--params", o.params_file, "plant parameter file (default: the documented aileron EMA)");
  app.add_option("--csv", o.csv, "write every grid point: wf,seed,<features>");
  app.add_option("--json", o.json, "write the summary as JSON");
  app.add_option("--from-csv", o.from_csv,
                 "analyse the points of an earlier --csv file instead of simulating "
                 "(the grid options then only label the output)");
  app.add_option("--min-accuracy", o.min_accuracy, "selection rule: minimum |accuracy|")->check(CLI::Range(0.0, 1.0));
  app.add_option("--fit-map", o.fit_features, "fit Eq. 19 for these features (the first one is the detector's)");
  app.add_option("--map-out", o.map_out, "write the fitted maps as a phm-anomaly configuration");
  app.add_flag("--detector-study", o.detector_study, "run both detectors on plant-model series");
  app.add_option("--map-in", o.map_in, "detector study: the maps (a --map-out file)");
  app.add_option("--study-seed", o.study.seed, "detector study seed");
  app.add_option("--degrading", o.study.degrading_series, "degrading series")->check(CLI::Range(0, 100000));
  app.add_option("--healthy", o.study.healthy_series, "healthy series")->check(CLI::Range(0, 100000));
  app.add_option("--healthy-length", o.study.healthy_length, "checks per healthy series")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--life-min", o.study.life_checks_min, "shortest life (checks from W_f,0 to 0.2)")
      ->check(CLI::Range(10, 100000));
  app.add_option("--life-max", o.study.life_checks_max, "longest life")->check(CLI::Range(10, 100000));
  app.add_option("--study-features", o.study_features, "features of the study (default f1 and the map file's)")
      ->delimiter(',');
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitConfig;
  }
  try {
    if (o.study.life_checks_max < o.study.life_checks_min) throw CLI::ValidationError("--life-max below --life-min");
    if (!o.map_out.empty() && o.fit_features.empty()) throw CLI::ValidationError("--map-out needs --fit-map");
    for (const std::string& f : o.fit_features) {
      if (!fa::feature_index(f)) throw CLI::ValidationError("--fit-map: unknown feature " + f);
    }
    if (o.detector_study && o.map_in.empty()) throw CLI::ValidationError("--detector-study needs --map-in");
  } catch (const CLI::ValidationError& e) {
    std::fprintf(stderr, "phm-feature-analysis: %s\n", e.what());
    return kExitConfig;
  }
  try {
    fa::PlantSetup setup;
    if (!o.params_file.empty()) {
      const auto loaded = phm::plant::load_params(o.params_file);
      if (!loaded) throw std::runtime_error(loaded.error);
      setup.params = *loaded;
    }
    setup.fault_model = o.fault_model == "eq5" ? phm::plant::FaultModel::kPaperEq5 : phm::plant::FaultModel::kInterTurn;
    setup.inverter = o.inverter == "switching" ? phm::plant::InverterLevel::kSwitching
                                               : phm::plant::InverterLevel::kAveraged;
    setup.faulted_phase = o.phase;
    o.study.jobs = o.grid.jobs;
    return o.detector_study ? run_detector_study(o, setup) : run_grid_study(o, setup);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "phm-feature-analysis: %s\n", e.what());
    return 1;
  }
}
