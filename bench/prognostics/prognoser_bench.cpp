// Speed of the prognoser with 500 particles (issue 6): one filter update (observe: model re-tuning over the
// 100-point window + SIR cycle) and one long-term prediction to end of life. Reference on this machine:
// NASA GSAP (C++) 0.38 ms/update and 16 ms/prediction; target ≥ 10× faster.
#include "synthetic_series.hpp"

#include "phm/prognostics/prognoser.hpp"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using phm::prognostics::FeatureSample;
using phm::prognostics::Prognoser;
using phm::prognostics::PrognoserConfig;
using phm::prognostics::RulEstimate;
using phm::prognostics::parse_prognoser_config;
namespace test = phm::prognostics::test;

PrognoserConfig bench_config() {
  PrognoserConfig cfg;  // defaults: N = 100 window, 500 particles
  cfg.with_threshold(24.0);
  return cfg;
}

// One observe() per iteration on the reference curve (EOL ≈ 526 h), from a state warmed up to t = 300 h.
void BM_FilterUpdate(benchmark::State& state) {
  const test::TrueCurve curve;
  const std::vector<FeatureSample> series = test::make_series(curve, 7, 0.3, 520.0);
  Prognoser warm(bench_config());
  std::size_t start = 0;
  while (series[start].flight_hours < 300.0) {
    warm.observe(series[start].flight_hours, series[start].feature);
    ++start;
  }
  Prognoser p = warm;
  std::size_t k = start;
  for (auto _ : state) {
    if (k == series.size()) {
      state.PauseTiming();
      p = warm;
      k = start;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(p.observe(series[k].flight_hours, series[k].feature));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FilterUpdate)->Unit(benchmark::kMicrosecond);

// One predict() to end of life (until 95 % of the weighted particles have failed) at a given time.
void BM_PredictToEol(benchmark::State& state) {
  const test::TrueCurve curve;
  const double t_p = static_cast<double>(state.range(0));
  const std::vector<FeatureSample> series = test::make_series(curve, 7, 0.3, t_p);
  Prognoser p(bench_config());
  for (const FeatureSample& s : series) p.observe(s.flight_hours, s.feature);
  RulEstimate last;
  for (auto _ : state) {
    last = p.predict();
    benchmark::DoNotOptimize(last);
  }
  state.counters["rul_p95_h"] = last.rul_p95_h;
  state.counters["valid"] = last.valid ? 1.0 : 0.0;
}
BENCHMARK(BM_PredictToEol)->Arg(300)->Arg(450)->Unit(benchmark::kMicrosecond);

// Persistence cost per sample for the service's state store (full state, ~30 kB of JSON).
void BM_SerializeState(benchmark::State& state) {
  const test::TrueCurve curve;
  Prognoser p(bench_config());
  for (const FeatureSample& s : test::make_series(curve, 7, 0.3, 350.0)) p.observe(s.flight_hours, s.feature);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = p.serialize();
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_SerializeState)->Unit(benchmark::kMicrosecond);

void BM_DeserializeState(benchmark::State& state) {
  const test::TrueCurve curve;
  Prognoser p(bench_config());
  for (const FeatureSample& s : test::make_series(curve, 7, 0.3, 350.0)) p.observe(s.flight_hours, s.feature);
  const std::string text = p.serialize();
  for (auto _ : state) benchmark::DoNotOptimize(Prognoser::deserialize(text));
}
BENCHMARK(BM_DeserializeState)->Unit(benchmark::kMicrosecond);

// The deployed configuration (deploy/config/prognostics.json: log feature scale, 50-point window, health
// map) and a history of 200 features on its scale: the reference curve mapped onto fv's range (Eq. 24 in
// the feature, log model scale), with seeded noise.
PrognoserConfig deployed_config() {
  std::ifstream in(PHM_DEPLOYED_PROGNOSTICS_CONFIG);
  const nlohmann::json j = nlohmann::json::parse(in);
  auto r = parse_prognoser_config(j.at("prognoser"));
  if (!r) throw std::runtime_error("deployed prognostics config: " + r.error);
  r.value->with_threshold(j.at("threshold").get<double>());
  return *r.value;
}

std::vector<FeatureSample> deployed_history(std::size_t n) {
  const test::TrueCurve curve;
  const double scale = 0.0234 / 24.0;  // the curve's threshold (24) onto fv's (0.0234)
  std::vector<FeatureSample> out;
  for (const FeatureSample& s : test::make_series(curve, 11, 0.3, 600.0)) {
    if (s.flight_hours < 100.0) continue;
    out.push_back(FeatureSample{s.flight_hours, std::max(scale * (s.feature - 4.8), 1e-5)});
    if (out.size() == n) break;
  }
  return out;
}

// The deployed configuration for a start on `threads` threads, with the start's variates made ahead
// (Prognoser::prepare_history_start, what phm-prognostics does at start-up) or not: the tables are per
// process and seed, so "not" is another seed, for which none is ever made (the same work).
PrognoserConfig start_config(const benchmark::State& state) {
  PrognoserConfig cfg = deployed_config();
  if (state.range(2) != 0) {
    Prognoser::prepare_history_start(cfg, static_cast<std::size_t>(state.range(0)));
  } else {
    cfg.filter.seed ^= 0x5eedULL;
  }
  return cfg;
}

// An actuator's first estimate in the default history mode (issue 9): Prognoser::initialize over the
// last 200 features before the detection, then one prediction; with 1 and 2 threads (wall time: the
// helper's processor time is not in the CPU column), the two-thread start with and without its variates
// made ahead (the third argument).
void BM_FirstEstimateFromHistory(benchmark::State& state) {
  const PrognoserConfig cfg = start_config(state);
  const std::vector<FeatureSample> history = deployed_history(static_cast<std::size_t>(state.range(0)));
  const auto threads = static_cast<unsigned>(state.range(1));
  Prognoser p(cfg);
  RulEstimate last;
  for (auto _ : state) {
    p.initialize(history, threads);
    last = p.predict();
    benchmark::DoNotOptimize(last);
  }
  state.counters["rul_p50_h"] = last.rul_p50_h;
}
BENCHMARK(BM_FirstEstimateFromHistory)
    ->Args({150, 1, 0})
    ->Args({150, 2, 0})
    ->Args({150, 1, 1})
    ->Args({150, 2, 1})
    ->Args({200, 1, 0})
    ->Args({200, 2, 0})
    ->Args({200, 1, 1})
    ->Args({200, 2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// The history's filter cycles alone (no prediction).
void BM_InitializeFromHistory(benchmark::State& state) {
  const PrognoserConfig cfg = start_config(state);
  const std::vector<FeatureSample> history = deployed_history(static_cast<std::size_t>(state.range(0)));
  const auto threads = static_cast<unsigned>(state.range(1));
  Prognoser p(cfg);
  for (auto _ : state) benchmark::DoNotOptimize(p.initialize(history, threads));
}
BENCHMARK(BM_InitializeFromHistory)
    ->Args({200, 1, 0})
    ->Args({200, 2, 0})
    ->Args({200, 1, 1})
    ->Args({200, 2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

// ---- The exposure model (issue 22): the deployed fv configuration, 500 particles, the §5.1 climate ----

#include "phm/prognostics/exposure_prognoser.hpp"

namespace {

using phm::prognostics::ExposureConfig;
using phm::prognostics::ExposurePrognoser;
using phm::prognostics::FutureExposure;

struct ExposureSetup {
  PrognoserConfig pc;
  ExposureConfig ec;
  std::shared_ptr<const FutureExposure> future;
  std::vector<double> hours, exposure, feature;  // checks every 0.75 h, fv from the health map of W_f
};

const ExposureSetup& exposure_setup() {
  static const ExposureSetup s = [] {
    ExposureSetup x;
    std::ifstream f(PHM_DEPLOYED_PROGNOSTICS_CONFIG);
    const nlohmann::json j = nlohmann::json::parse(f);
    x.pc = deployed_config();
    auto e = phm::prognostics::parse_exposure_config(j.at("exposure"));
    if (!e) throw std::runtime_error(e.error);
    x.ec = *e.value;
    x.future = std::make_shared<const FutureExposure>(x.ec);
    // ln W_f = ln 1e-4 + 0.05·E, E at 0.55 per flight hour; fv the map's feature at W_f with 20 % noise.
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, 0.2);
    for (int k = 0; k < 800; ++k) {
      const double h = 0.75 * k, e = 0.55 * h;
      x.hours.push_back(h);
      x.exposure.push_back(e);
      x.feature.push_back(x.pc.health_map.feature_at_log(std::log(1e-4) + 0.05 * e) * std::exp(g(rng)));
    }
    return x;
  }();
  return s;
}

ExposurePrognoser warmed(std::size_t upto) {
  const ExposureSetup& s = exposure_setup();
  ExposurePrognoser p(s.pc, s.ec, s.future);
  for (std::size_t k = 0; k < upto; ++k) p.observe(s.hours[k], s.exposure[k], s.feature[k]);
  return p;
}

// One observe() (propagation in exposure, the censored or Student-t update, resampling and the kernel when
// due) from a filter started 100 checks before.
void BM_ExposureFilterUpdate(benchmark::State& state) {
  const ExposureSetup& s = exposure_setup();
  const std::size_t start = 340;
  const ExposurePrognoser warm = warmed(start);
  ExposurePrognoser p = warm;
  std::size_t k = start;
  for (auto _ : state) {
    if (k == s.hours.size()) {
      state.PauseTiming();
      p = warm;
      k = start;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(p.observe(s.hours[k], s.exposure[k], s.feature[k]));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ExposureFilterUpdate)->Unit(benchmark::kMicrosecond);

// One predict() to end of life through the sampled future missions.
void BM_ExposurePredictToEol(benchmark::State& state) {
  const ExposurePrognoser p = warmed(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(p.predict());
}
BENCHMARK(BM_ExposurePredictToEol)->Arg(300)->Arg(500)->Unit(benchmark::kMicrosecond);

// The start at a detection: 50-sample window, adaptive importance sampling (3 rounds × 8 draws per particle).
void BM_ExposureStart(benchmark::State& state) {
  const ExposureSetup& s = exposure_setup();
  for (auto _ : state) {
    ExposurePrognoser p(s.pc, s.ec, s.future);
    for (std::size_t k = 200; k < 260; ++k) p.observe(s.hours[k], s.exposure[k], s.feature[k], false);
    p.start_if_ready();
    benchmark::DoNotOptimize(p.active());
  }
}
BENCHMARK(BM_ExposureStart)->Unit(benchmark::kMillisecond);

// The futures, built once per process (128 futures × 1024 missions).
void BM_ExposureFutures(benchmark::State& state) {
  const ExposureSetup& s = exposure_setup();
  for (auto _ : state) benchmark::DoNotOptimize(FutureExposure(s.ec).mean_exposure_per_hour());
}
BENCHMARK(BM_ExposureFutures)->Unit(benchmark::kMillisecond);

}  // namespace
