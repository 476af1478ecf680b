// Real-time factor of one 1-second §4 pair test (both actuators + surface), per inverter level,
// execution mode and averaged-level integrator. The counter "realtime_x" is simulated seconds per CPU second.
// The inter-turn rows compare, in one process, the default (quasi-steady fault loop for
// tau_f < 10 us) with the full model (reduction off: the former kAuto, CVODE for tau_f < 2.5 us).
// Counters per test: steps, rhs (RHS evaluations; IMEX: explicit + implicit part), lu (dense LU
// factorisations), restarts (switching level: smooth pieces between PWM edges). The BM_Floor*
// rows time the pieces every integrator needs (one pair RHS, one 2 kHz controller sample, one
// carrier-valley current loop, the acquisition of one test): docs/performance.md "Plant model", and
// the floor analysis in docs/history/performance-plant.md ("Cost floor").
#include <benchmark/benchmark.h>

#include <string>

#include "phm/plant_sim/actuator_model.hpp"
#include "phm/plant_sim/plant_sim.hpp"

namespace {

using namespace phm::plant;

void run(benchmark::State& state, InverterLevel level, ExecutionMode mode, double wf, bool reduce = true,
         AveragedIntegrator integrator = AveragedIntegrator::kAuto, void (*configure)(SolverOptions&) = nullptr) {
  const PlantParams p = default_params();
  HealthState mon;
  mon.fault_ratio[0] = wf;
  std::uint64_t seed = 1;
  double steps = 0, rhs = 0, setups = 0, restarts = 0, local = 0, fallback = 0;
  for (auto _ : state) {
    TestOptions o;
    o.seed = seed++;
    o.inverter = level;
    o.execution = mode;
    o.solver.averaged = integrator;
    if (!reduce) o.solver.quasi_steady_fault_loop_below_s = 0.0;
    if (integrator == AveragedIntegrator::kExponentialRk) apply_plant_path(PlantPath::kFast, o);  // + ziggurat noise
    if (configure) configure(o.solver);
    PairTestResult r = run_pair_test(p, mon, HealthState{}, o);
    benchmark::DoNotOptimize(r.monitored.i_a.data());
    steps += static_cast<double>(r.stats.steps);
    rhs += static_cast<double>(r.stats.rhs_evals);
    setups += static_cast<double>(r.stats.linear_setups);
    restarts += static_cast<double>(r.stats.restarts);
    local += static_cast<double>(r.stats.exp_rk_local_macro_steps);
    fallback += static_cast<double>(r.stats.erk_fallback_macro_steps);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["realtime_x"] = benchmark::Counter(p.test.duration_s * n, benchmark::Counter::kIsRate);
  state.counters["steps"] = steps / n;        // per test (monolithic: the pair's integrator)
  state.counters["rhs"] = rhs / n;            // RHS evaluations per test (IMEX: explicit + implicit part)
  state.counters["lu"] = setups / n;          // dense LU factorisations per test (CVODE, ARKStep)
  state.counters["restarts"] = restarts / n;  // integrator restarts (switching: smooth pieces)
  if (integrator == AveragedIntegrator::kExponentialRk) {
    state.counters["local"] = local / n;        // macro steps in the fast path's local mode
    state.counters["fallback"] = fallback / n;  // macro steps by the reference ERK (current PI saturated)
  }
}

void BM_PairTestAveragedMonolithic(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0);
}
// The experimental exponential fast partition under MRIStep (kExponentialMri), same runs.
void BM_PairTestAveragedMonolithicExpMri(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kExponentialMri);
}
// The fast path (issue 23) as a run selects it: kExponentialRk at its defaults and the ziggurat noise.
void BM_PairTestAveragedMonolithicExpRk(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kExponentialRk);
}
void BM_PairTestAveragedCoSimExpRk(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kCoSimulation, 0.0, true, AveragedIntegrator::kExponentialRk);
}
void BM_PairTestAveragedCoSim(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kCoSimulation, 0.0);
}
void BM_PairTestAveragedInterTurn03(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.3);
}
void BM_PairTestSwitchingMonolithic(benchmark::State& s) {
  run(s, InverterLevel::kSwitching, ExecutionMode::kMonolithic, 0.0);
}
void BM_PairTestSwitchingCoSim(benchmark::State& s) {
  run(s, InverterLevel::kSwitching, ExecutionMode::kCoSimulation, 0.0);
}

// Implicit / IMEX alternatives and the fixed-step ERK experiment (docs/plant-model.md, "Implicit and
// IMEX integrators"), same runs as BM_PairTestAveragedMonolithic.
void BM_PairTestAveragedCvode(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kCvodeBdf);
}
void BM_PairTestAveragedCvodeRtol1e3(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kCvodeBdf,
      [](SolverOptions& o) { o.rtol = 1e-3; });
}
void BM_PairTestAveragedCvodeReinitRtol1e3(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kCvodeBdf,
      [](SolverOptions& o) {
        o.rtol = 1e-3;
        o.reinit_each_macro_step = true;
      });
}
void BM_PairTestAveragedArkImex(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kArkImex);
}
void BM_PairTestAveragedArkImexFullJacRtol1e2(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kArkImex,
      [](SolverOptions& o) {
        o.rtol = 1e-2;
        o.imex_actuator_jacobian = true;
      });
}
void BM_PairTestAveragedFixedErk7(benchmark::State& s) {
  run(s, InverterLevel::kAveraged, ExecutionMode::kMonolithic, 0.0, true, AveragedIntegrator::kAuto,
      [](SolverOptions& o) { o.erk_fixed_steps_per_macro_step = 7; });
}

// Cost floor: the pieces every integrator needs, without any integrator.
ActuatorState typical_state(const ActuatorModel& m) {
  ActuatorState x = m.initial_state();
  x[kIa] = 8.0;
  x[kIb] = -3.0;
  x[kOmegaM] = 100.0;
  x[kOmegaS] = 25.0;
  x[kDefl] += 1e-3;  // in contact
  x[kSensIa] = 7.9;
  x[kSensIb] = -3.1;
  x[kSensIc] = -4.8;
  x[kXiD] = 1.0;
  x[kXiQ] = 20.0;
  return x;
}
// One RHS evaluation of the pair: both actuators' Eq. 1-12 (the surface, Eq. 13, is two lines).
void BM_FloorPairRhs(benchmark::State& state) {
  TestOptions o;
  const PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
  ActuatorModel a(plan.spec[0]), b(plan.spec[1]);
  ActuatorState xa = typical_state(a), xb = typical_state(b), da, db;
  double t = 0;
  for (auto _ : state) {
    xa[kThetaS] += 1e-6;  // defeat caching
    benchmark::DoNotOptimize(a.derivatives(xa.data(), 4000.0 + t, da.data()));
    benchmark::DoNotOptimize(b.derivatives(xb.data(), -4000.0 - t, db.data()));
    benchmark::ClobberMemory();
    t += 1e-9;
  }
}
// One 2 kHz controller sample of the pair: resolver, LVDT, load cell (noise, quantisation,
// filters), position/force/speed loops and the force-fighting compensation.
void BM_FloorPairControllerUpdate(benchmark::State& state) {
  TestOptions o;
  const PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
  ActuatorModel a(plan.spec[0]), b(plan.spec[1]);
  const ActuatorState xa = typical_state(a), xb = typical_state(b);
  std::uint64_t k = 0;
  for (auto _ : state) {
    const double t = static_cast<double>(k) * 5e-4;
    a.sample_outer_sensors(k, t, xa.data(), 4000.0);
    b.sample_outer_sensors(k, t, xb.data(), -4000.0);
    const Exchange ea = a.local_output(k, xa.data()), eb = b.local_output(k, xb.data());
    a.update_outer_loops(t, eb);
    b.update_outer_loops(t, ea);
    benchmark::DoNotOptimize(a.iq_reference());
    ++k;
  }
}
// The acquisition of one test: 2 actuators x 5000 samples (10 kHz over 0.5 s) of every channel
// (3 currents, 3 voltages: noise, 12-bit quantisation; 3 theoretical currents by inverse Park).
void acquisition_per_test(benchmark::State& state, NormalMethod noise) {
  TestOptions o;
  o.noise = noise;
  const PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
  for (auto _ : state) {
    state.PauseTiming();
    ActuatorModel a(plan.spec[0]), b(plan.spec[1]);
    ActuatorState xa = typical_state(a), xb = typical_state(b);
    state.ResumeTiming();
    for (int s = 0; s < 5000; ++s) {
      const double t = 0.5 + s * 1e-4;
      xa[kThetaS] += 1e-4;
      xb[kThetaS] += 1e-4;
      a.acquire(t, xa.data(), 4000.0);
      b.acquire(t, xb.data(), -4000.0);
    }
    benchmark::DoNotOptimize(a.take_window().i_a.data());
    benchmark::DoNotOptimize(b.take_window().i_a.data());
  }
}
void BM_FloorAcquisitionPerTest(benchmark::State& s) { acquisition_per_test(s, NormalMethod::kBoxMuller); }
void BM_FloorAcquisitionPerTestZiggurat(benchmark::State& s) { acquisition_per_test(s, NormalMethod::kZiggurat); }

// Switching level: the digital current loop of the pair at one carrier valley (ADC noise and
// quantisation, Park, PI, next duty cycles), 20 000 times per simulated second.
void BM_FloorPairPwmPeriodStart(benchmark::State& state) {
  TestOptions o;
  o.inverter = InverterLevel::kSwitching;
  const PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
  ActuatorModel a(plan.spec[0]), b(plan.spec[1]);
  ActuatorState xa = typical_state(a), xb = typical_state(b);
  double t = 0;
  for (auto _ : state) {
    xa[kThetaS] += 1e-5;
    benchmark::DoNotOptimize(a.pwm_period_start(t, xa.data()));
    benchmark::DoNotOptimize(b.pwm_period_start(t, xb.data()));
    t += 5e-5;
  }
}

BENCHMARK(BM_PairTestAveragedMonolithicExpRk)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedCoSimExpRk)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedMonolithic)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedCvode)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedCvodeRtol1e3)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedCvodeReinitRtol1e3)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedArkImex)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedArkImexFullJacRtol1e2)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PairTestAveragedFixedErk7)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FloorPairRhs)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_FloorPairControllerUpdate)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_FloorPairPwmPeriodStart)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_FloorAcquisitionPerTest)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FloorAcquisitionPerTestZiggurat)->Unit(benchmark::kMillisecond);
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
      if (!reduce && wf < 2e-3)
        b->Iterations(3);
      else
        b->MinTime(1.0);
    }
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
