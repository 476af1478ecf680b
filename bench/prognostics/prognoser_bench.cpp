// Speed of the prognoser with 500 particles (issue 6): one filter update (observe: model re-tuning over the
// 100-point window + SIR cycle) and one long-term prediction to end of life. Reference on this machine:
// NASA GSAP (C++) 0.38 ms/update and 16 ms/prediction; target ≥ 10× faster.
#include "synthetic_series.hpp"

#include "phm/prognostics/prognoser.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using phm::prognostics::FeatureSample;
using phm::prognostics::Prognoser;
using phm::prognostics::PrognoserConfig;
using phm::prognostics::RulEstimate;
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

}  // namespace
