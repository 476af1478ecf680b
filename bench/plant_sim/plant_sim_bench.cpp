// Real-time factor of one 1-second §4 pair test (both actuators + surface), per inverter level,
// execution mode and averaged-level integrator. The counter "realtime_x" is simulated seconds per CPU second.
// The inter-turn rows compare, in one process, the default (quasi-steady fault loop for
// tau_f < 10 us) with the full model (reduction off: the former kAuto, CVODE for tau_f < 2.5 us).
#include <benchmark/benchmark.h>

#include <string>

#include "phm/plant_sim/plant_sim.hpp"

namespace {

using namespace phm::plant;

void run(benchmark::State& state, InverterLevel level, ExecutionMode mode, double wf, bool reduce = true,
         AveragedIntegrator integrator = AveragedIntegrator::kAuto) {
  const PlantParams p = default_params();
  HealthState mon;
  mon.fault_ratio[0] = wf;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    TestOptions o;
    o.seed = seed++;
    o.inverter = level;
    o.execution = mode;
    o.solver.averaged = integrator;
    if (!reduce) o.solver.quasi_steady_fault_loop_below_s = 0.0;
    PairTestResult r = run_pair_test(p, mon, HealthState{}, o);
    benchmark::DoNotOptimize(r.monitored.i_a.data());
  }
  state.counters["realtime_x"] =
      benchmark::Counter(p.test.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_PairTestAveragedMonolithic(benchmark::State& s) { run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0); }
// The experimental exponential fast partition under MRIStep (kExponentialMri), same runs.
void BM_PairTestAveragedMonolithicExpMri(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kExponentialMri);
}
void BM_PairTestAveragedCoSim(benchmark::State& s) { run(s, InverterLevel::kAveraged, ExecutionMode::kCoSimulation, 0.0); }
void BM_PairTestAveragedInterTurn03(benchmark::State& s) { run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.3); }
void BM_PairTestSwitchingMonolithic(benchmark::State& s) { run(s, InverterLevel::kSwitching, ExecutionMode::kMonolithic, 0.0); }
void BM_PairTestSwitchingCoSim(benchmark::State& s) { run(s, InverterLevel::kSwitching, ExecutionMode::kCoSimulation, 0.0); }

BENCHMARK(BM_PairTestAveragedMonolithic)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedMonolithicExpMri)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedCoSim)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedInterTurn03)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestSwitchingMonolithic)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PairTestSwitchingCoSim)->Unit(benchmark::kMillisecond)->Iterations(2);

// Cost per test against W_f (inter-turn model, averaged, monolithic): reduced and full.
const int kRegistered = [] {
  for (double wf : {1e-4, 1e-3, 1e-2, 0.05}) {
    for (bool reduce : {true, false}) {
      const std::string name = std::string("BM_PairTestAveragedInterTurn/wf:") + std::to_string(wf).substr(0, 6) +
                               (reduce ? "/quasi_steady" : "/full");
      auto* b = benchmark::RegisterBenchmark(name.c_str(), [wf, reduce](benchmark::State& s) {
        run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, wf, reduce);
      });
      b->Unit(benchmark::kMillisecond);
      if (!reduce && wf < 2e-3) b->Iterations(3); else b->MinTime(1.0);
    }
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
