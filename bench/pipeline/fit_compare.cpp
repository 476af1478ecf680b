// fit_compare.cpp: phm-fit-compare (bench/pipeline). The features of every window of the recorded plant
// life by the service's frequency refinement (Newton, estimate_fundamental) and by the previous one
// (Brent, estimate_fundamental_brent): the largest absolute and relative difference of every feature,
// how many windows each refinement decided, the Newton passes, and the CPU time per window of both.
// Figures in docs/history/performance-pipeline.md ("Frequency refinement by Newton's method").
//
//   phm-fit-compare --record FILE [--life 200] [--repeat 5]
#include "recorded_life.hpp"

#include "phm/feature/features.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <map>

namespace {

using namespace phm;

feature::WindowView view_of(const bench::Recorded& r) {
  feature::WindowView w;
  w.actuator_id = "cmp";
  w.test_id = 1;
  w.flight_hours = r.flight_hours;
  w.sample_rate_hz = 10000.0;
  w.i_a = r.ch[0];
  w.i_b = r.ch[1];
  w.i_c = r.ch[2];
  w.v_a = r.ch[3];
  w.v_b = r.ch[4];
  w.v_c = r.ch[5];
  w.ihat_a = r.ch[6];
  w.ihat_b = r.ch[7];
  w.ihat_c = r.ch[8];
  return w;
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

// A measurement tool: an exception out of it ends it through std::terminate, which prints it.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  std::string record;
  std::size_t life = 200;
  int repeat = 5;
  CLI::App app{"phm-fit-compare: Newton against Brent frequency refinement on the recorded plant windows"};
  app.add_option("--record", record, "file of the recorded life (made when missing or of another length)")->required();
  app.add_option("--life", life, "windows in the recorded life");
  app.add_option("--repeat", repeat, "timing repetitions over the life");
  CLI11_PARSE(app, argc, argv);
  std::vector<bench::Recorded> windows;
  if (auto l = bench::load(record, life)) {
    windows = std::move(*l);
  } else {
    windows = bench::record_life(life, 1);
    bench::save(record, windows);
  }
  feature::FeatureOptions newton, brent;
  brent.refinement = feature::Refinement::kBrent;
  std::map<std::string, std::pair<double, double>> diff;  // feature -> (max abs, max rel)
  std::map<std::string, int> decided;
  std::map<int, int> passes;
  double max_dw_rel = 0.0;
  double max_rms_rel = 0.0;  // four-lane sum of squares against the previous scalar sum
  auto scalar_rms = [](const std::vector<float>& x) {
    double s = 0.0;
    for (float v : x) s += static_cast<double>(v) * static_cast<double>(v);
    return std::sqrt(s / static_cast<double>(x.size()));
  };
  for (const auto& r : windows) {
    const feature::WindowView w = view_of(r);
    const feature::Features fn = feature::compute_features(w, newton);
    const feature::Features fb = feature::compute_features(w, brent);
    const feature::FundamentalFit fit = feature::estimate_fundamental(w.i_a, w.i_b, w.i_c, newton.min_cycles);
    decided[fit.refinement == feature::Refinement::kNewton  ? "newton"
            : fit.refinement == feature::Refinement::kBrent ? "brent"
                                                            : "none"]++;
    passes[fit.passes]++;
    for (int p = 0; p < 3; ++p) {
      const double old = scalar_rms(r.ch[p]);
      if (old > 0.0) max_rms_rel = std::max(max_rms_rel, std::abs(fn.rms_a[p] - old) / old);
    }
    if (std::isfinite(fb.fundamental_hz) && fb.fundamental_hz != 0.0) {
      max_dw_rel = std::max(max_dw_rel, std::abs(fn.fundamental_hz - fb.fundamental_hz) / std::abs(fb.fundamental_hz));
    }
    for (std::string_view name : feature::kFeatureNames) {
      const double a = *feature::feature_value(fn, name), b = *feature::feature_value(fb, name);
      auto& d = diff[std::string(name)];
      if (std::isnan(a) != std::isnan(b)) {
        d.first = d.second = std::numeric_limits<double>::infinity();
        continue;
      }
      if (std::isnan(a)) continue;
      d.first = std::max(d.first, std::abs(a - b));
      if (b != 0.0) d.second = std::max(d.second, std::abs(a - b) / std::abs(b));
    }
  }
  auto time_per_window = [&](const feature::FeatureOptions& o) {
    double sink = 0.0;
    const double t0 = cpu_seconds();
    for (int k = 0; k < repeat; ++k) {
      for (const auto& r : windows) sink += feature::compute_features(view_of(r), o).i_neg_a;
    }
    const double t = (cpu_seconds() - t0) / (static_cast<double>(repeat) * static_cast<double>(windows.size()));
    return std::pair{t, sink};
  };
  const auto [t_brent, s1] = time_per_window(brent);
  const auto [t_newton, s2] = time_per_window(newton);
  nlohmann::json j;
  j["windows"] = windows.size();
  j["samples_per_channel"] = windows.front().ch[0].size();
  for (const auto& [name, d] : diff) j["max_difference"][name] = {{"abs", d.first}, {"rel", d.second}};
  j["max_fundamental_rel_difference"] = max_dw_rel;
  j["max_rms_rel_difference_to_scalar_sum"] = max_rms_rel;
  for (const auto& [k, v] : decided) j["refinement"][k] = v;
  for (const auto& [k, v] : passes) j["newton_passes"][std::to_string(k)] = v;
  j["cpu_ms_per_window"] = {{"brent", 1e3 * t_brent}, {"newton", 1e3 * t_newton}};
  j["checksum"] = s1 + s2;  // keeps the timed work from being optimised away
  std::cout << j.dump(2) << std::endl;
  return 0;
}
