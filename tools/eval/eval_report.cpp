// eval_report.cpp: see eval_report.hpp.
#include "eval_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>

namespace phm::eval {

namespace {

std::ofstream open_out(const std::filesystem::path& p) {
  std::ofstream out(p);
  if (!out) throw std::runtime_error(p.string() + ": cannot open for writing");
  out << std::setprecision(10);
  return out;
}

std::string num(double v, int prec = 6) {
  if (!std::isfinite(v)) return "nan";
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

std::string pct(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "—";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f %%", decimals, 100.0 * v);
  return b;
}

const char* to_string(DetectionClass k) {
  switch (k) {
    case DetectionClass::kNone: return "none";
    case DetectionClass::kFalseEarly: return "false_early";
    case DetectionClass::kTimely: return "timely";
    case DetectionClass::kLate: return "late";
    case DetectionClass::kHealthyFalse: return "healthy_false";
  }
  return "?";
}

int faulty_index(const LifeResult& l) { return l.winding_fault[0] ? 0 : (l.winding_fault[1] ? 1 : -1); }

}  // namespace

void write_predictions_csv(const std::filesystem::path& path, const std::vector<LifeResult>& lives, std::size_t c) {
  std::ofstream out = open_out(path);
  out << "dataset,t_pred_h,lambda,rul_true_h,rul_p05_h,rul_p50_h,rul_p95_h\n";
  for (const LifeResult& life : lives) {
    const int f = faulty_index(life);
    if (f < 0 || life.outputs.size() <= c) continue;
    const auto& rul = life.outputs[c][f].rul;
    if (rul.empty()) continue;
    const prognostics::GroundTruth truth{rul.front().flight_hours, life.t_eol_h};
    for (const RulRecord& r : rul) {
      const bool known = std::isfinite(life.t_eol_h) && life.t_eol_h > truth.t_detect_h;
      out << life.dataset << ',' << num(r.flight_hours, 10) << ','
          << (known ? num(truth.lambda_at(r.flight_hours), 10) : "nan") << ','
          << (known ? num(truth.rul_at(r.flight_hours), 10) : "nan") << ',' << num(r.p05, 10) << ',' << num(r.p50, 10)
          << ',' << num(r.p95, 10) << '\n';
    }
  }
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

void write_life_csv(const std::filesystem::path& path, const LifeResult& life,
                    const std::vector<Configuration>& configs) {
  std::ofstream out = open_out(path);
  out << "test_id,flight_hours,check,monitored,wf_true_" << life.actuators[0] << ",wf_true_" << life.actuators[1];
  for (auto n : feature::kFeatureNames) out << ',' << n;
  for (const auto& c : configs) out << ",confidence_" << c.feature << '_' << c.detector;
  out << '\n';
  std::vector<std::map<std::uint64_t, double>> conf(configs.size());
  for (std::size_t c = 0; c < configs.size(); ++c) {
    for (int a = 0; a < 2; ++a) {
      for (const auto& r : life.outputs[c][a].anomaly) conf[c][r.test_id] = r.confidence;
    }
  }
  for (const TestRecord& t : life.tests) {
    out << t.test_id << ',' << num(t.flight_hours, 10) << ',' << (t.post_flight ? "post" : "pre") << ','
        << life.actuators[t.monitored] << ',' << num(t.wf_true[0], 8) << ',' << num(t.wf_true[1], 8);
    for (double v : t.features) out << ',' << (t.feature_ok ? num(v, 8) : "nan");
    for (std::size_t c = 0; c < configs.size(); ++c) {
      auto it = conf[c].find(t.test_id);
      out << ',' << (it == conf[c].end() ? "nan" : num(it->second, 6));
    }
    out << '\n';
  }
}

nlohmann::json summary_json(const std::vector<ConfigSummary>& summaries, const std::vector<LifeResult>& lives,
                            const std::optional<FeatureStudy>& study, const RunInfo& info) {
  nlohmann::json j;
  j["tool"] = "phm-eval";
  j["command"] = info.command_line;
  j["seed"] = info.seed;
  j["jobs"] = info.jobs;
  j["wall_s"] = info.wall_s;
  j["max_hours"] = info.max_hours;
  j["scenarios"] = info.scenarios;
  j["plant_tests"] = info.tests;
  j["definitions"] = "docs/eval.md";
  nlohmann::json ls = nlohmann::json::array();
  for (const LifeResult& l : lives) {
    ls.push_back({{"dataset", l.dataset},
                  {"t_eol_h", json_number(l.t_eol_h)},
                  {"final_hours", l.final_hours},
                  {"tests", l.tests.size()},
                  {"plant_failures", l.plant_failures},
                  {"first_plant_error", l.first_plant_error},
                  {"wall_s", l.wall_s},
                  {"error", l.error}});
  }
  j["lives"] = ls;
  nlohmann::json cs = nlohmann::json::array();
  for (const ConfigSummary& s : summaries) {
    nlohmann::json c;
    c["configuration"] = s.name;
    c["feature"] = s.feature;
    c["detector"] = s.detector;
    c["lives"] = s.lives;
    c["faulty_series"] = s.faulty_series;
    c["healthy_series"] = s.healthy_series;
    c["detections"] = {{"timely", s.timely},
                       {"late", s.late},
                       {"missed", s.missed_none},
                       {"false_early", s.false_early},
                       {"healthy_false", s.healthy_false}};
    c["mean_fault_ratio_at_detection"] = json_number(s.mean_wf_at_detection);
    c["mean_flight_hours_at_detection"] = json_number(s.mean_hours_at_detection);
    c["type1_rate"] = json_number(s.type1_rate);
    c["type2_rate"] = json_number(s.type2_rate);
    c["healthy_decisions"] = s.healthy_decisions;
    c["healthy_per_decision_type1"] = json_number(s.healthy_per_decision_type1);
    c["scored_lives"] = s.scored_lives;
    c["predictions"] = s.predictions;
    c["invalid_predictions_in_scope"] = s.invalid_predictions;
    c["mean_ra"] = json_number(s.mean_ra);
    c["mean_ra_lambda_grid"] = json_number(s.mean_ra_lambda_grid);
    c["mean_cra_at_end"] = json_number(s.mean_cra);
    c["alpha"] = 0.2;
    c["alpha_lambda_fraction"] = json_number(s.alpha_lambda_fraction);
    c["alpha_lambda_at_0_5_fraction"] = json_number(s.alpha_lambda_05_fraction);
    c["prognostic_horizon_mean_h"] = json_number(s.mean_ph_h);
    c["prognostic_horizon_cone_mean_h"] = json_number(s.mean_ph_cone_h);
    c["prognostic_horizon_cone_relative"] = json_number(s.mean_ph_relative);
    c["coverage_5_95"] = json_number(s.coverage);
    c["exact_state_reference"] = {{"mean_ra", json_number(s.reference_mean_ra)},
                                  {"mean_ra_lambda_grid", json_number(s.reference_mean_ra_lambda_grid)},
                                  {"mean_cra_at_end", json_number(s.reference_mean_cra)},
                                  {"alpha_lambda_fraction", json_number(s.reference_alpha_lambda_fraction)}};
    c["exposure_state_reference"] = {{"mean_ra", json_number(s.xref_mean_ra)},
                                     {"mean_ra_lambda_grid", json_number(s.xref_mean_ra_lambda_grid)},
                                     {"mean_cra_at_end", json_number(s.xref_mean_cra)},
                                     {"alpha_lambda_fraction", json_number(s.xref_alpha_lambda_fraction)},
                                     {"coverage_5_95", json_number(s.xref_coverage)}};
    nlohmann::json pl = nlohmann::json::array();
    for (const LifeMetrics& m : s.per_life) {
      pl.push_back({{"dataset", m.dataset},
                    {"detection", to_string(m.detection)},
                    {"wf_at_detection", json_number(m.wf_at_detection)},
                    {"t_detect_h", json_number(m.t_detect_h)},
                    {"t_eol_h", json_number(m.t_eol_h)},
                    {"scored", m.scored},
                    {"predictions", m.predictions},
                    {"mean_ra", json_number(m.accuracy.mean_ra)},
                    {"mean_ra_lambda_grid", json_number(m.accuracy.mean_ra_lambda_grid)},
                    {"cra", json_number(m.accuracy.cra)},
                    {"inside_cone", m.accuracy.inside_cone},
                    {"in_scope", m.accuracy.in_scope},
                    {"ph_h", m.ph_h},
                    {"ph_cone_h", m.ph_cone_h},
                    {"covered", m.covered},
                    {"covered_total", m.covered_total},
                    {"reference",
                     {{"mean_ra", json_number(m.reference.mean_ra)},
                      {"mean_ra_lambda_grid", json_number(m.reference.mean_ra_lambda_grid)},
                      {"cra", json_number(m.reference.cra)},
                      {"inside_cone", m.reference.inside_cone},
                      {"in_scope", m.reference.in_scope}}}});
    }
    c["per_life"] = pl;
    cs.push_back(c);
  }
  j["configurations"] = cs;
  if (study) {
    nlohmann::json fs = nlohmann::json::array();
    for (const auto& r : study->rows) {
      fs.push_back({{"feature", r.name},
                    {"computable", r.computable},
                    {"accuracy", json_number(r.accuracy)},
                    {"precision", json_number(r.precision)},
                    {"sensitivity", json_number(r.sensitivity)}});
    }
    j["feature_study"] = {{"command", study->command}, {"points", study->wf.size()}, {"features", fs}};
  }
  if (!info.bus_note.empty()) j["bus"] = info.bus_note;
  return j;
}

void print_table(std::ostream& out, const std::vector<ConfigSummary>& summaries,
                 const std::optional<FeatureStudy>& study, const RunInfo& info) {
  struct Paper {
    double wf, t1, t2, ra, cra;
  };
  // §5.4 and §6.2 of the paper; NaN where the paper gives no figure for that configuration.
  const std::map<std::string, Paper> paper{{"f1/data", {0.1271, 0.05, 0.05, 0.8655, 0.8784}},
                                           {"f1/pf", {0.1048, 0.081, 0.067, kNaN, kNaN}},
                                           {"fv/data", {0.1175, kNaN, kNaN, 0.8791, 0.931}}};
  out << "\nphm-eval: " << (summaries.empty() ? 0 : summaries.front().lives) << " lives, " << info.tests
      << " plant tests, " << std::fixed << std::setprecision(1) << info.wall_s << " s wall, " << info.jobs << " jobs\n";
  out.unsetf(std::ios::fixed);
  char line[320];
  std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s %9s %9s %9s %9s\n", "config", "source", "W_f at det.",
                "type I", "type II", "mean RA", "CRA end", "in α-λ", "PH (h)", "cover.");
  out << line;
  for (const ConfigSummary& s : summaries) {
    auto it = paper.find(s.name);
    if (it != paper.end()) {
      const Paper& p = it->second;
      std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s %9s %9s %9s %9s\n", s.name.c_str(), "paper",
                    pct(p.wf).c_str(), pct(p.t1, 1).c_str(), pct(p.t2, 1).c_str(), pct(p.ra).c_str(),
                    pct(p.cra).c_str(), "—", "—", "—");
      out << line;
    }
    char ph[32];
    std::snprintf(ph, sizeof ph, "%.0f", s.mean_ph_cone_h);
    std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s %9s %9s %9s %9s\n", s.name.c_str(), "ours",
                  pct(s.mean_wf_at_detection).c_str(), pct(s.type1_rate, 1).c_str(), pct(s.type2_rate, 1).c_str(),
                  pct(s.mean_ra).c_str(), pct(s.mean_cra).c_str(), pct(s.alpha_lambda_fraction, 0).c_str(),
                  std::isfinite(s.mean_ph_cone_h) ? ph : "—", pct(s.coverage, 0).c_str());
    out << line;
    std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s\n", "", "count",
                  (std::to_string(s.timely + s.late) + "/" + std::to_string(s.faulty_series)).c_str(),
                  (std::to_string(s.false_early + s.healthy_false) + "/" +
                   std::to_string(s.faulty_series + s.healthy_series))
                      .c_str(),
                  (std::to_string(s.missed_none + s.late) + "/" + std::to_string(s.faulty_series)).c_str(),
                  (std::to_string(s.scored_lives) + " lives").c_str());
    out << line;
    std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s   (mean RA at t_λ, λ = 0.1 … 0.9)\n", "", "RA(λ)", "",
                  "", "", pct(s.mean_ra_lambda_grid).c_str());
    out << line;
    if (s.scored_lives > 0) {
      std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s %9s %9s   (exact W_f; RA(λ) %s)\n", "", "exact", "",
                    "", "", pct(s.reference_mean_ra).c_str(), pct(s.reference_mean_cra).c_str(),
                    pct(s.reference_alpha_lambda_fraction, 0).c_str(), pct(s.reference_mean_ra_lambda_grid).c_str());
      out << line;
      std::snprintf(line, sizeof line, "%-10s %-6s %12s %9s %9s %9s %9s %9s %9s %9s   (exposure ref.; RA(λ) %s)\n", "",
                    "expos.", "", "", "", pct(s.xref_mean_ra).c_str(), pct(s.xref_mean_cra).c_str(),
                    pct(s.xref_alpha_lambda_fraction, 0).c_str(), "", pct(s.xref_coverage, 0).c_str(),
                    pct(s.xref_mean_ra_lambda_grid).c_str());
      out << line;
    }
  }
  if (study) {
    for (const auto& r : study->rows) {
      if (r.name != "f1" && r.name != "fv") continue;
      std::snprintf(line, sizeof line, "§4.1 %-5s accuracy %.3f (paper f1 0.932)  precision %s (paper f1 3.94 %%)\n",
                    r.name.c_str(), r.accuracy, pct(r.precision).c_str());
      out << line;
    }
  }
  out << "(type I: false detections / series; type II: faulty series missed by W_f 0.2; PH: α-λ cone band, α = 0.2;"
         " exact: a predictor that sees the true W_f, Eq. 7 rate so far; exposure ref.: the true W_f against the flown exposure, the climatology's futures; definitions in docs/eval.md)\n";
}

std::vector<double> cra_versus_lambda(const LifeMetrics& m, const std::vector<double>& lambdas) {
  std::vector<double> out;
  if (!m.scored) return std::vector<double>(lambdas.size(), kNaN);
  const prognostics::GroundTruth truth{m.t_detect_h, m.t_eol_h};
  const prognostics::AccuracySeries acc = prognostics::accuracy_series(m.rul, truth);
  for (double l : lambdas) {
    std::vector<double> ra, w;
    for (const auto& p : acc.points) {
      if (p.lambda <= l) {
        ra.push_back(p.ra);
        w.push_back(p.lambda);
      }
    }
    out.push_back(prognostics::cumulative_relative_accuracy(ra, w));
  }
  return out;
}

// ---- report.html --------------------------------------------------------------------------------

namespace {

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

struct Figure {
  std::string file, title, caption;
  bool drawn = false;
};

}  // namespace

std::vector<std::string> write_report(const std::filesystem::path& dir, const std::vector<LifeResult>& lives,
                                      const std::vector<Configuration>& configs,
                                      const std::vector<ConfigSummary>& summaries,
                                      const std::optional<FeatureStudy>& study, const RunInfo& info,
                                      const std::vector<LifeResult>& multi_fault_lives) {
  std::vector<std::string> notes;
  const std::filesystem::path pd = dir / "plots";
  std::filesystem::create_directories(pd);
  std::ostringstream gp;
  gp << "set terminal pngcairo noenhanced size 900,520 font 'DejaVu Sans,10'\nset grid\nset key outside right top\n"
        "set datafile missing 'nan'\n";
  std::vector<Figure> figs;
  const std::size_t c0 = 0;  // the primary configuration
  const ConfigSummary* s0 = summaries.empty() ? nullptr : &summaries[0];

  // Fig. 5: feature candidates against W_f (§4.1 grid), each normalised by its healthy mean.
  if (study && !study->wf.empty()) {
    std::ofstream d = open_out(pd / "fig05_features.dat");
    d << "# wf";
    for (auto n : feature::kFeatureNames) d << ' ' << n;
    d << '\n';
    std::vector<double> healthy(kFeatureCount, 0.0);
    std::vector<int> hn(kFeatureCount, 0);
    for (std::size_t i = 0; i < study->wf.size(); ++i) {
      if (study->wf[i] != 0.0) continue;
      for (std::size_t k = 0; k < kFeatureCount; ++k) {
        if (std::isfinite(study->values[i][k])) {
          healthy[k] += study->values[i][k];
          ++hn[k];
        }
      }
    }
    for (std::size_t k = 0; k < kFeatureCount; ++k) healthy[k] = hn[k] ? healthy[k] / hn[k] : kNaN;
    for (std::size_t i = 0; i < study->wf.size(); ++i) {
      d << study->wf[i];
      for (std::size_t k = 0; k < kFeatureCount; ++k) d << ' ' << num(study->values[i][k] / healthy[k], 8);
      d << '\n';
    }
    gp << "set output 'fig05_features.png'\nset title 'Fig. 5: feature candidates against W_f (value / healthy mean)'\n"
          "set xlabel 'fault ratio W_f'\nset ylabel 'feature / healthy mean'\nset logscale y\n"
          "plot for [k=2:"
       << kFeatureCount + 1
       << "] 'fig05_features.dat' using 1:k with points pt 7 ps 0.4 title columnheader(k)\n"
          "unset logscale y\n";
    figs.push_back(
        {"fig05_features.png", "Fig. 5: feature candidates against W_f",
         "Every feature of phm_feature_core on the §4.1 grid (" + study->command +
             "), divided by its mean at W_f = 0 (log scale). Each point is one plant test with its own §4.1 variations."});
  }

  // Choose the lives shown: the first scored one, and the slowest and fastest scored ones.
  int first = -1, slow = -1, fast = -1;
  if (s0) {
    for (std::size_t i = 0; i < s0->per_life.size(); ++i) {
      if (!s0->per_life[i].scored) continue;
      if (first < 0) first = static_cast<int>(i);
      if (slow < 0 || s0->per_life[i].t_eol_h > s0->per_life[slow].t_eol_h) slow = static_cast<int>(i);
      if (fast < 0 || s0->per_life[i].t_eol_h < s0->per_life[fast].t_eol_h) fast = static_cast<int>(i);
    }
  }
  const int shown = first >= 0 ? first : (lives.empty() ? -1 : 0);

  // Fig. 7: detection confidence over time (both actuators of one life, every configuration).
  if (shown >= 0) {
    const LifeResult& l = lives[shown];
    std::ofstream d = open_out(pd / "fig07_confidence.dat");
    for (std::size_t c = 0; c < configs.size(); ++c) {
      for (int a = 0; a < 2; ++a) {
        d << "# " << configs[c].name() << ' ' << l.actuators[a] << '\n';
        for (const auto& r : l.outputs[c][a].anomaly) d << r.flight_hours << ' ' << r.confidence << '\n';
        d << "\n\n";
      }
    }
    std::ofstream w = open_out(pd / "fig07_wf.dat");
    for (const auto& t : l.tests) w << t.flight_hours << ' ' << t.wf_true[0] << ' ' << t.wf_true[1] << '\n';
    gp << "set output 'fig07_confidence.png'\nset title 'Fig. 7: detection confidence, " << l.dataset
       << "'\nset xlabel 'flight hours'\nset ylabel 'confidence'\nset y2label 'true W_f'\nset y2tics\nset yrange [0:1.05]\n"
          "set y2range [0:0.65]\nplot ";
    int idx = 0;
    for (std::size_t c = 0; c < configs.size(); ++c) {
      for (int a = 0; a < 2; ++a) {
        gp << "'fig07_confidence.dat' index " << idx++ << " using 1:2 with lines lw 1.5 title '" << configs[c].name()
           << ' ' << l.actuators[a] << "', ";
      }
    }
    gp << "'fig07_wf.dat' using 1:2 axes x1y2 with lines dt 2 lc rgb 'black' title 'true W_f " << l.actuators[0]
       << "'\n"
       << "unset y2tics\nunset y2label\nset autoscale y\nset autoscale y2\n";
    figs.push_back(
        {"fig07_confidence.png", "Fig. 7: detection confidence over time",
         "Confidence of every configuration's detector on both actuators of " + l.dataset +
             " (the healthy one should stay low), with the true W_f of the faulty actuator (dashed, right axis)."});
  }

  // Fig. 10: prognosis fan (RUL 5/50/95 % against prediction time) and the true RUL.
  // Returns the largest true RUL written (the y range: the 95 % points of early estimates can be far off).
  auto write_fan = [&](int i, const std::string& stem) {
    const LifeMetrics& m = s0->per_life[i];
    double ymax = 0.0;
    std::ofstream d = open_out(pd / (stem + ".dat"));
    d << "# t lambda rul_true p05 p50 p95\n";
    const prognostics::GroundTruth truth{m.t_detect_h, m.t_eol_h};
    for (const auto& p : m.rul) {
      if (!p.valid) continue;
      d << p.t_h << ' ' << truth.lambda_at(p.t_h) << ' ' << truth.rul_at(p.t_h) << ' ' << p.rul_p05_h << ' '
        << p.rul_p50_h << ' ' << p.rul_p95_h << '\n';
      ymax = std::max(ymax, truth.rul_at(p.t_h));
    }
    return ymax;
  };
  if (first >= 0) {
    const double ymax = write_fan(first, "fig10_fan");
    const LifeMetrics& m = s0->per_life[first];
    gp << "set output 'fig10_fan.png'\nset title 'Fig. 10: prognosis, " << m.dataset << " (" << configs[c0].name()
       << ")'\nset xlabel 'flight hours'\nset ylabel 'RUL (h)'\nset yrange [0:" << 3.0 * ymax
       << "]\n"
          "plot 'fig10_fan.dat' using 1:4:6 with filledcurves fs transparent solid 0.25 lc rgb '#4070c0' title '5–95 %',"
          " '' using 1:5 with lines lw 2 lc rgb '#203a80' title '50 %', '' using 1:3 with lines lw 2 dt 2 lc rgb 'black' title 'true RUL'\n"
          "set autoscale y\n";
    figs.push_back(
        {"fig10_fan.png", "Fig. 10: prognosis fan",
         "RUL percentiles 5/50/95 % published by the prognostics service from detection (t = " + num(m.t_detect_h, 4) +
             " h) to the true end of life (" + num(m.t_eol_h, 4) + " h, W_f = 0.6)."});
  }
  // Fig. 11, 12: α-λ, slow and fast life.
  auto alpha_lambda_fig = [&](int i, const std::string& stem, const std::string& title) {
    const double ymax = write_fan(i, stem);
    gp << "set output '" << stem << ".png'\nset title '" << title << ", " << s0->per_life[i].dataset << " (t_EOL "
       << num(s0->per_life[i].t_eol_h, 4)
       << " h, y axis cut at 2.5 x the largest true RUL)'\nset xlabel 'λ'\nset ylabel 'RUL (h)'\nset xrange [0:1]\nset yrange [0:"
       << 2.5 * ymax
       << "]\n"
          "plot '"
       << stem
       << ".dat' using 2:(0.8*$3):(1.2*$3) with filledcurves fs transparent solid 0.15 lc rgb '#30a030' title 'α = 0.2 cone',"
          " '' using 2:3 with lines lw 2 dt 2 lc rgb 'black' title 'true RUL',"
          " '' using 2:5:4:6 with yerrorbars pt 7 ps 0.5 lc rgb '#203a80' title 'RUL 50 % (5–95 %)'\nset autoscale x\nset autoscale y\n";
    figs.push_back({stem + ".png", title,
                    "α-λ accuracy of " + s0->per_life[i].dataset + ": " +
                        std::to_string(s0->per_life[i].accuracy.inside_cone) + " of " +
                        std::to_string(s0->per_life[i].accuracy.in_scope) + " predictions inside the cone."});
  };
  if (slow >= 0) alpha_lambda_fig(slow, "fig11_alpha_lambda_slow", "Fig. 11: α-λ, slow degradation");
  if (fast >= 0 && fast != slow) alpha_lambda_fig(fast, "fig12_alpha_lambda_fast", "Fig. 12: α-λ, fast degradation");

  // Fig. 13: RA and CRA per data set, Fig. 14: CRA against λ.
  if (s0 && s0->scored_lives > 0) {
    std::ofstream d = open_out(pd / "fig13_ra_cra.dat");
    d << "dataset RA CRA RA_lambda exact_RA_lambda\n";
    for (const auto& m : s0->per_life) {
      d << m.dataset << ' ' << num(100 * m.accuracy.mean_ra) << ' ' << num(100 * m.accuracy.cra) << ' '
        << num(100 * m.accuracy.mean_ra_lambda_grid) << ' ' << num(100 * m.reference.mean_ra_lambda_grid) << '\n';
    }
    gp << "set output 'fig13_ra_cra.png'\nset title 'Fig. 13: mean RA and CRA at end per data set ("
       << configs[c0].name()
       << ")'\nset style data histogram\nset style histogram cluster gap 1\nset style fill solid 0.8 border -1\n"
          "set xtics rotate by -45\nset xlabel ''\nset ylabel '% (clipped to [-100, 100])'\nset yrange [-100:100]\nset key below\n"
          "plot 'fig13_ra_cra.dat' using 2:xtic(1) title 'mean RA', '' using 3 title 'CRA', '' using 4 title 'RA at t_λ',"
          " '' using 5 title 'exact-state reference, RA at t_λ'\n"
          "unset style data\nset style fill empty\nset xtics norotate\nset autoscale y\nset key default\n";
    figs.push_back({"fig13_ra_cra.png", "Fig. 13: RA and CRA per data set",
                    "Mean relative accuracy (Eq. 26) over every prediction, cumulative relative accuracy at the end of "
                    "prediction (Eq. 27, w = λ), the mean RA at t_λ (λ = 0.1 … 0.9), and the same for the exact-state "
                    "reference: a predictor that sees the true W_f (docs/eval.md). Bars are clipped to ±100 %."});
    std::vector<double> lambdas;
    for (int k = 1; k <= 50; ++k) lambdas.push_back(k / 50.0);
    std::ofstream e = open_out(pd / "fig14_cra_lambda.dat");
    int blocks = 0;
    for (const auto& m : s0->per_life) {
      if (!m.scored) continue;
      const auto cra = cra_versus_lambda(m, lambdas);
      e << "# " << m.dataset << '\n';
      for (std::size_t k = 0; k < lambdas.size(); ++k) e << lambdas[k] << ' ' << num(100 * cra[k]) << '\n';
      e << "\n\n";
      ++blocks;
    }
    gp << "set output 'fig14_cra_lambda.png'\nset title 'Fig. 14: CRA against λ (" << configs[c0].name()
       << ")'\nset xlabel 'λ'\nset ylabel 'CRA (%)'\nset yrange [*:100]\nunset key\n"
          "plot for [i=0:"
       << blocks - 1 << "] 'fig14_cra_lambda.dat' index i using 1:2 with lines lw 1.2\nset key\nset autoscale y\n";
    figs.push_back({"fig14_cra_lambda.png", "Fig. 14: CRA against λ",
                    "CRA (Eq. 27) of the predictions made up to λ, one line per data set."});
  }

  // §7 multi-fault cases: detection confidence on the actuator with degraded magnets, per configuration.
  if (!multi_fault_lives.empty()) {
    std::ofstream d = open_out(pd / "fig15_multifault.dat");
    int idx = 0;
    std::ostringstream plot;
    for (const LifeResult& l : multi_fault_lives) {
      for (std::size_t c = 0; c < configs.size() && c < l.outputs.size(); ++c) {
        for (int a = 0; a < 2; ++a) {
          if (!(l.magnet_health[a] < 1.0)) continue;  // the actuator with the degraded magnets
          d << "# " << l.dataset << ' ' << configs[c].name() << '\n';
          for (const auto& r : l.outputs[c][a].anomaly) d << r.flight_hours << ' ' << r.confidence << '\n';
          d << "\n\n";
          plot << (idx ? ", " : "") << "'fig15_multifault.dat' index " << idx << " using 1:2 with lines lw 1.5 title '"
               << configs[c].name() << " (" << l.dataset << ")'";
          ++idx;
        }
      }
    }
    if (idx > 0) {
      gp << "set output 'fig15_multifault.png'\nset title '§7: 30 % magnet degradation, sound windings'\n"
            "set xlabel 'flight hours'\nset ylabel 'confidence'\nset yrange [0:1.05]\nplot "
         << plot.str() << "\nset autoscale y\n";
      figs.push_back(
          {"fig15_multifault.png", "§7 multi-fault: magnet degradation",
           "Detection confidence on an actuator whose magnets are 30 % degraded and whose windings are sound: "
           "any detection is a false positive for the turn-to-turn short."});
    }
  }

  {
    std::ofstream g = open_out(pd / "figures.gp");
    g << gp.str();
  }
  if (!have_gnuplot()) {
    notes.push_back(
        "gnuplot is not installed (Debian package gnuplot-nox): figures skipped; data and script in plots/");
  } else {
    const std::string cmd = "cd '" + pd.string() + "' && gnuplot figures.gp > gnuplot.log 2>&1";
    if (std::system(cmd.c_str()) != 0) notes.push_back("gnuplot failed: see plots/gnuplot.log");
  }
  for (Figure& f : figs) f.drawn = std::filesystem::exists(pd / f.file);

  std::ofstream h = open_out(dir / "report.html");
  h << "<!doctype html>\n<html><head><meta charset='utf-8'><title>phm-eval report</title>\n"
       "<style>body{font-family:sans-serif;max-width:1000px;margin:auto;padding:1em}table{border-collapse:collapse}"
       "td,th{border:1px solid #aaa;padding:3px 8px;text-align:right}th{background:#eee}td:first-child{text-align:left}"
       "img{max-width:100%}pre{background:#f4f4f4;padding:6px;overflow-x:auto}</style></head><body>\n"
       "<h1>phm-eval: the paper's evaluation on our system</h1>\n<p>Command: <code>"
    << html_escape(info.command_line) << "</code><br>" << lives.size() << " lives, " << info.tests << " plant tests, "
    << num(info.wall_s, 4) << " s wall on " << info.jobs << " threads. Scenarios: " << html_escape(info.scenarios)
    << ". Definitions: docs/eval.md.</p>\n";
  std::ostringstream table;
  print_table(table, summaries, study, info);
  h << "<h2>Figures beside the paper's</h2>\n<pre>" << html_escape(table.str()) << "</pre>\n";
  h << "<table><tr><th>configuration</th><th>mean W_f at detection</th><th>type I</th><th>type II</th><th>mean RA</th>"
       "<th>RA at t_λ</th><th>CRA at end</th><th>in α-λ cone</th><th>PH (cone, h)</th><th>5–95 % coverage</th>"
       "<th>scored lives</th><th>exact-state reference: mean RA / RA at t_λ / CRA</th></tr>\n";
  for (const auto& s : summaries) {
    h << "<tr><td>" << s.name << "</td><td>" << pct(s.mean_wf_at_detection) << "</td><td>" << pct(s.type1_rate, 1)
      << "</td><td>" << pct(s.type2_rate, 1) << "</td><td>" << pct(s.mean_ra) << "</td><td>"
      << pct(s.mean_ra_lambda_grid) << "</td><td>" << pct(s.mean_cra) << "</td><td>" << pct(s.alpha_lambda_fraction, 0)
      << "</td><td>" << num(s.mean_ph_cone_h, 4) << "</td><td>" << pct(s.coverage, 0) << "</td><td>" << s.scored_lives
      << "/" << s.lives << "</td><td>" << pct(s.reference_mean_ra) << " / " << pct(s.reference_mean_ra_lambda_grid)
      << " / " << pct(s.reference_mean_cra) << "</td></tr>\n";
  }
  h << "</table>\n";
  if (!info.bus_note.empty()) h << "<h2>Bus run</h2>\n<pre>" << html_escape(info.bus_note) << "</pre>\n";
  for (const Figure& f : figs) {
    h << "<h2>" << html_escape(f.title) << "</h2>\n";
    if (f.drawn) {
      h << "<img src='plots/" << f.file << "' alt='" << html_escape(f.title) << "'>\n";
    } else {
      h << "<p><b>Not drawn</b> (see the notes below); data in plots/.</p>\n";
    }
    h << "<p>" << html_escape(f.caption) << "</p>\n";
  }
  if (figs.empty()) notes.push_back("no figure: no life was scored (end of life not reached or no detection)");
  if (!study) notes.push_back("Fig. 5 and the §4.1 accuracy/precision: not run (use --feature-study)");
  if (multi_fault_lives.empty())
    notes.push_back("§7 multi-fault cases: not run (use --multi-fault deploy/scenarios/index.tsv)");
  if (!notes.empty()) {
    h << "<h2>Notes</h2><ul>\n";
    for (const auto& n : notes) h << "<li>" << html_escape(n) << "</li>\n";
    h << "</ul>\n";
  }
  h << "</body></html>\n";
  return notes;
}

}  // namespace phm::eval
