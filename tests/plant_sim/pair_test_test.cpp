// System-level validation of the pair test: design target, balance, fault signature growth,
// determinism, tolerance convergence, energy balance, co-simulation vs monolithic, switching level.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "phm/plant_sim/plant_sim.hpp"

namespace phm::plant {
namespace {

struct Rms3 {
  double r[3];
  double f1() const { return (r[0] + r[1] + r[2]) / 3; }
  double f3() const {
    const double d[3] = {std::abs(r[0] - r[1]), std::abs(r[0] - r[2]), std::abs(r[1] - r[2])};
    return std::max({d[0], d[1], d[2]}) - std::min({d[0], d[1], d[2]});
  }
};

double rms(const std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += static_cast<double>(x) * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}
Rms3 window_rms(const AcquisitionWindow& w) { return {{rms(w.i_a), rms(w.i_b), rms(w.i_c)}}; }

HealthState faulted(double wf, int phase = 0) {
  HealthState h;
  h.fault_ratio[static_cast<std::size_t>(phase)] = wf;
  return h;
}

// A short test (for the expensive switching level): same profile, 0.2 s, last 0.1 s acquired.
PlantParams short_test_params() {
  PlantParams p = default_params();
  p.test.duration_s = 0.2;
  p.test.acquisition_start_s = 0.1;
  p.test.force_ramp_time_s = 0.05;
  return p;
}

TEST(PairTest, HealthyF1WithoutStepLoadIsTheFiveToSixAmpereDesignTarget) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    TestOptions o;
    o.seed = seed;
    PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
    plan.load.force_n = 0.0;  // isolates the design point: 40 % nominal force, no gust
    for (auto& s : plan.spec) s.load = plan.load;
    const PairTestResult r = run_pair_test_monolithic(plan);
    const double f1 = window_rms(r.monitored).f1();
    EXPECT_GT(f1, 5.0) << "seed " << seed;
    EXPECT_LT(f1, 6.0) << "seed " << seed;
    EXPECT_NEAR(r.opposing_truth.mean_rod_force_n, -4000.0, 60.0);
    EXPECT_LT(r.monitored_truth.rms_position_error_m, 2e-4);
  }
}

TEST(PairTest, AcquisitionWindowHasTheLastHalfSecondOfEveryChannel) {
  TestOptions o;
  o.seed = 3;
  const PairTestResult r = run_pair_test(default_params(), HealthState{}, HealthState{}, o);
  for (const AcquisitionWindow* w : {&r.monitored, &r.opposing}) {
    EXPECT_EQ(w->sample_rate_hz, 10000.0);
    EXPECT_EQ(w->start_time_s, 0.5);
    EXPECT_EQ(w->i_a.size(), 5000u);
    EXPECT_EQ(w->i_c.size(), 5000u);
    EXPECT_EQ(w->v_b.size(), 5000u);
    EXPECT_EQ(w->ihat_c.size(), 5000u);
    EXPECT_GE(w->winding_temp_c, r.ambient_temp_c);
  }
  o.voltage_sensors = false;
  const PairTestResult nv = run_pair_test(default_params(), HealthState{}, HealthState{}, o);
  EXPECT_TRUE(nv.monitored.v_a.empty());
  EXPECT_EQ(nv.monitored.i_a, r.monitored.i_a);  // voltage sensors do not disturb the currents
}

TEST(PairTest, HealthyCurrentsAreBalancedF3NearZero) {
  for (std::uint64_t seed : {1u, 2u}) {
    TestOptions o;
    o.seed = seed;
    const Rms3 h = window_rms(run_pair_test(default_params(), HealthState{}, HealthState{}, o).monitored);
    const Rms3 f = window_rms(run_pair_test(default_params(), faulted(0.2), HealthState{}, o).monitored);
    EXPECT_LT(h.f3(), 0.01 * h.f1());
    EXPECT_LT(h.f3(), 0.25 * f.f3());
  }
}

TEST(PairTest, FaultedPhaseRmsGrowsMonotonicallyWithFaultRatio) {
  for (FaultModel model : {FaultModel::kPaperEq5, FaultModel::kInterTurn}) {
    TestOptions o;
    o.seed = 5;
    o.fault_model = model;
    double prev = 0.0;
    for (double wf = 0.0; wf <= 0.7001; wf += 0.1) {
      const PairTestResult r = run_pair_test(default_params(), faulted(wf, 1), HealthState{}, o);
      const double now = r.monitored_truth.phase_current_rms_a[1];
      EXPECT_GT(now, prev) << (model == FaultModel::kPaperEq5 ? "Eq. 5" : "inter-turn") << " W_f " << wf;
      prev = now;
    }
  }
}

TEST(PairTest, SameSeedGivesBitIdenticalSamples) {
  TestOptions o;
  o.seed = 77;
  const PairTestResult a = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
  const PairTestResult b = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
  EXPECT_EQ(a.monitored.i_a, b.monitored.i_a);
  EXPECT_EQ(a.monitored.v_c, b.monitored.v_c);
  EXPECT_EQ(a.opposing.i_b, b.opposing.i_b);
  EXPECT_EQ(a.monitored.ihat_a, b.monitored.ihat_a);
  o.seed = 78;
  const PairTestResult c = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
  EXPECT_NE(a.monitored.i_a, c.monitored.i_a);
}

TEST(PairTest, SwitchingLevelIsBitDeterministicToo) {
  TestOptions o;
  o.seed = 4;
  o.inverter = InverterLevel::kSwitching;
  const PairTestResult a = run_pair_test(short_test_params(), HealthState{}, HealthState{}, o);
  const PairTestResult b = run_pair_test(short_test_params(), HealthState{}, HealthState{}, o);
  EXPECT_EQ(a.monitored.i_a, b.monitored.i_a);
  EXPECT_EQ(a.opposing.v_a, b.opposing.v_a);
}

TEST(PairTest, HalvingTolerancesChangesCurrentRmsByLessThanOneTenthPercent) {
  for (InverterLevel level : {InverterLevel::kAveraged, InverterLevel::kSwitching}) {
    TestOptions o;
    o.seed = 21;
    o.inverter = level;
    const PlantParams p = level == InverterLevel::kAveraged ? default_params() : short_test_params();
    const PairTestResult a = run_pair_test(p, faulted(0.3), HealthState{}, o);
    o.solver.rtol *= 0.5;
    o.solver.atol_scale *= 0.5;
    const PairTestResult b = run_pair_test(p, faulted(0.3), HealthState{}, o);
    for (int j = 0; j < 3; ++j) {
      const double ra = a.monitored_truth.phase_current_rms_a[static_cast<std::size_t>(j)];
      const double rb = b.monitored_truth.phase_current_rms_a[static_cast<std::size_t>(j)];
      EXPECT_LT(std::abs(ra - rb) / rb, 1e-3) << "phase " << j;
      const double oa = a.opposing_truth.phase_current_rms_a[static_cast<std::size_t>(j)];
      const double ob = b.opposing_truth.phase_current_rms_a[static_cast<std::size_t>(j)];
      EXPECT_LT(std::abs(oa - ob) / ob, 1e-3) << "phase " << j;
    }
  }
}

TEST(PairTest, CvodeAndErkAgreeOnTheAveragedLevel) {
  TestOptions o;
  o.seed = 8;
  const PairTestResult a = run_pair_test(default_params(), faulted(0.2), HealthState{}, o);
  o.solver.averaged = AveragedIntegrator::kCvodeBdf;
  o.solver.rtol = 1e-5;
  const PairTestResult b = run_pair_test(default_params(), faulted(0.2), HealthState{}, o);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_NEAR(a.monitored_truth.phase_current_rms_a[j] / b.monitored_truth.phase_current_rms_a[j], 1.0, 1e-3);
}

TEST(PairTest, EnergyBalanceClosesWithinOnePercent) {
  for (FaultModel model : {FaultModel::kPaperEq5, FaultModel::kInterTurn}) {
    TestOptions o;
    o.seed = 6;
    o.fault_model = model;
    o.energy_audit = true;
    const PairTestResult r = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
    ASSERT_TRUE(r.energy.has_value());
    const EnergyAudit& e = *r.energy;
    EXPECT_GT(e.electrical_input_j, 0.0);
    EXPECT_GT(e.copper_loss_j, 0.0);
    EXPECT_GT(e.friction_loss_j, 0.0);
    EXPECT_GE(e.efficiency_loss_j, 0.0);
    EXPECT_LT(e.residual_relative(), 0.01);
  }
}

TEST(PairTest, CoSimulationMatchesMonolithicWithinHalfAPercent) {
  for (double wf : {0.0, 0.4}) {
    TestOptions o;
    o.seed = 31;
    const PairTestResult mono = run_pair_test(default_params(), faulted(wf), HealthState{}, o);
    o.execution = ExecutionMode::kCoSimulation;
    const PairTestResult co = run_pair_test(default_params(), faulted(wf), HealthState{}, o);
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(co.monitored_truth.phase_current_rms_a[j] / mono.monitored_truth.phase_current_rms_a[j], 1.0, 5e-3);
      EXPECT_NEAR(co.opposing_truth.phase_current_rms_a[j] / mono.opposing_truth.phase_current_rms_a[j], 1.0, 5e-3);
    }
    EXPECT_NEAR(window_rms(co.monitored).f1() / window_rms(mono.monitored).f1(), 1.0, 5e-3);
  }
}

TEST(PairTest, CoSimulationSideEnforcesTheExchangeProtocol) {
  TestOptions o;
  o.seed = 2;
  const PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
  CoSimActuator a;
  a.begin_test(ActuatorRole::kMonitored, plan.spec[0]);
  const Exchange e0 = a.local_output(0);
  EXPECT_EQ(e0.step, 0u);
  EXPECT_NEAR(e0.rod_position_m, default_params().test.initial_rod_position_m, 1e-12);
  Exchange wrong = e0;
  wrong.step = 1;
  EXPECT_THROW(a.advance(0, wrong), std::invalid_argument);
  EXPECT_THROW(a.local_output(3), std::logic_error);
  EXPECT_THROW(a.finish(), std::logic_error);
}

TEST(PairTest, SwitchingLevelRippleChangesRmsOnlySlightly) {
  TestOptions o;
  o.seed = 10;
  const PairTestResult avg = run_pair_test(short_test_params(), HealthState{}, HealthState{}, o);
  o.inverter = InverterLevel::kSwitching;
  const PairTestResult sw = run_pair_test(short_test_params(), HealthState{}, HealthState{}, o);
  const double fa = window_rms(avg.monitored).f1(), fs = window_rms(sw.monitored).f1();
  EXPECT_NEAR(fs / fa, 1.0, 0.02);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_NEAR(sw.monitored_truth.phase_current_rms_a[j] / avg.monitored_truth.phase_current_rms_a[j], 1.0, 0.02);
}

PairTestResult run_without_step_load(std::uint64_t seed, const HealthState& monitored) {
  TestOptions o;
  o.seed = seed;
  PairTestPlan plan = make_pair_test_plan(default_params(), monitored, HealthState{}, o);
  plan.load.force_n = 0.0;  // the monitored actuator is motoring against the 40 % force
  for (auto& s : plan.spec) s.load = plan.load;
  return run_pair_test_monolithic(plan);
}

TEST(PairTest, MagnetDegradationAndEfficiencyLossRaiseTheMonitoredCurrents) {
  const double base = window_rms(run_without_step_load(14, HealthState{}).monitored).f1();
  HealthState magnets;
  magnets.magnet_health = 0.7;
  const double mag = window_rms(run_without_step_load(14, magnets).monitored).f1();
  HealthState eff;
  eff.efficiency_factor = 0.8;
  const double ef = window_rms(run_without_step_load(14, eff).monitored).f1();
  EXPECT_NEAR(mag / base, 1.0 / 0.7, 0.05);  // same torque with 70 % flux
  EXPECT_GT(ef, 1.1 * base);
}

TEST(PairTest, ThetaHatFollowsTheMeasuredCurrentsWhenHealthy) {
  TestOptions o;
  o.seed = 15;
  const PairTestResult r = run_pair_test(default_params(), HealthState{}, HealthState{}, o);
  double num = 0, den = 0;
  for (std::size_t s = 0; s < r.monitored.i_a.size(); ++s) {
    const double d = r.monitored.i_a[s] - r.monitored.ihat_a[s];
    num += d * d;
    den += static_cast<double>(r.monitored.ihat_a[s]) * r.monitored.ihat_a[s];
  }
  EXPECT_LT(std::sqrt(num / den), 0.05);
}

TEST(PairTest, WritesTheWaveformsAsCsv) {
  TestOptions o;
  o.seed = 1;
  const PairTestResult r = run_pair_test(short_test_params(), faulted(0.2), HealthState{}, o);
  const std::string path = ::testing::TempDir() + "waves.csv";
  write_waveforms_csv(r, path);
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t_s,mon_i_a,mon_i_b,mon_i_c,mon_v_a", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, r.monitored.i_a.size());
  EXPECT_THROW(write_waveforms_csv(r, "/nonexistent/dir/w.csv"), std::runtime_error);
}

}  // namespace
}  // namespace phm::plant

namespace phm::plant {
namespace {

PairTestResult run_active_active(double ff_gain) {
  TestOptions o;
  o.seed = 17;
  PairTestPlan plan = make_pair_test_plan(default_params(), HealthState{}, HealthState{}, o);
  plan.load.force_n = 0.0;
  for (int a = 0; a < 2; ++a) {
    ActuatorTestSpec& s = plan.spec[static_cast<std::size_t>(a)];
    s.load = plan.load;
    s.role = ActuatorRole::kActiveActive;  // both in position on the same ramp (§2)
    s.nominal.control.force_fighting_gain = ff_gain;
    s.nominal.sensors.lvdt_offset_m = a == 0 ? 50e-6 : -50e-6;  // 100 um rigging mismatch
  }
  return run_pair_test_monolithic(plan);
}

TEST(PairTest, ForceFightingCompensationEqualisesTheLoads) {
  const PairTestResult off = run_active_active(0.0);
  const PairTestResult on = run_active_active(default_params().control.force_fighting_gain);
  const double fight_off = 0.5 * std::abs(off.monitored_truth.mean_rod_force_n - off.opposing_truth.mean_rod_force_n);
  const double fight_on = 0.5 * std::abs(on.monitored_truth.mean_rod_force_n - on.opposing_truth.mean_rod_force_n);
  // Without equalisation the loops hold the mismatch against k_s: about 50 um x k_s = 250 N each.
  EXPECT_NEAR(fight_off, 50e-6 * default_params().surface.stiffness_n_per_m, 60.0);
  EXPECT_LT(fight_on, 0.2 * fight_off);
}

}  // namespace
}  // namespace phm::plant

namespace phm::plant {
namespace {

TEST(PairTest, StiffOnsetOfAnInterTurnFaultIsIntegratedAndContinuous) {
  // W_f = 1e-4 (the mission simulator's W_f0): the shorted loop's time constant is 0.6 us; the
  // automatic choice treats the loop as quasi-steady (with that reduction off: CVODE BDF). The
  // result must join the healthy one continuously.
  TestOptions o;
  o.seed = 23;
  const PairTestResult healthy = run_pair_test(default_params(), HealthState{}, HealthState{}, o);
  const PairTestResult onset = run_pair_test(default_params(), faulted(1e-4), HealthState{}, o);
  EXPECT_GT(onset.monitored_truth.fault_current_rms_a, 0.0);
  EXPECT_LT(onset.monitored_truth.fault_current_rms_a, 0.1);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_NEAR(onset.monitored_truth.phase_current_rms_a[j] / healthy.monitored_truth.phase_current_rms_a[j], 1.0,
                1e-3);
}

TEST(PairTest, RejectsAnEnergyAuditOfACoSimulation) {
  TestOptions o;
  o.execution = ExecutionMode::kCoSimulation;
  o.energy_audit = true;
  EXPECT_THROW(run_pair_test(default_params(), HealthState{}, HealthState{}, o), std::invalid_argument);
}

}  // namespace
}  // namespace phm::plant

namespace phm::plant {
namespace {

// The quasi-steady (singular-perturbation) reduction of a very fast shorted-turn loop, used by
// kAuto for tau_f < 10 us, against the full model integrated by the same ERK with the same
// tolerances and seed. Measured (phm_plant_sweep --qss-check, 1 s tests, seed 1): phase RMS
// 0.0022 % (W_f 1e-4) and 0.0019 % (1e-3), loop RMS 0.008 % / 0.010 %; forced at W_f 0.05 it
// would be 0.33 % / 0.69 %, which is why the threshold stops at 10 us. 0.2 s profile (cost).
TEST(PairTest, QuasiSteadyFaultLoopMatchesTheFullModel) {
  for (double wf : {1e-4, 1e-3}) {
    TestOptions o;
    o.seed = 7;
    const PairTestPlan plan = make_pair_test_plan(short_test_params(), faulted(wf), HealthState{}, o);
    EXPECT_TRUE(ActuatorModel(plan.spec[0]).fault_loop_quasi_steady()) << wf;
    const PairTestResult reduced = run_pair_test(short_test_params(), faulted(wf), HealthState{}, o);
    o.solver.averaged = AveragedIntegrator::kArkodeErk;  // full model, same integrator
    const PairTestResult full = run_pair_test(short_test_params(), faulted(wf), HealthState{}, o);
    for (std::size_t j = 0; j < 3; ++j)
      EXPECT_NEAR(reduced.monitored_truth.phase_current_rms_a[j] / full.monitored_truth.phase_current_rms_a[j], 1.0,
                  1e-3)
          << wf;
    EXPECT_NEAR(reduced.monitored_truth.fault_current_rms_a / full.monitored_truth.fault_current_rms_a, 1.0, 1e-3)
        << wf;
    const Rms3 a = window_rms(reduced.monitored), b = window_rms(full.monitored);
    EXPECT_NEAR(a.f1() / b.f1(), 1.0, 1e-3) << wf;
    EXPECT_NEAR(a.f3(), b.f3(), 1e-3) << wf;  // A; the healthy f3 is about 0.01 A
  }
}

// Cost: with the reduction the stiff onset (W_f = 1e-4) takes no more integrator work than a
// healthy test (deterministic counts, not timings).
TEST(PairTest, StiffOnsetCostsNoMoreThanAHealthyTest) {
  TestOptions o;
  o.seed = 9;
  const PairTestResult healthy = run_pair_test(default_params(), HealthState{}, HealthState{}, o);
  const PairTestResult onset = run_pair_test(default_params(), faulted(1e-4), HealthState{}, o);
  EXPECT_LE(onset.stats.rhs_evals, healthy.stats.rhs_evals * 11 / 10);
  EXPECT_LE(onset.stats.steps, healthy.stats.steps * 11 / 10);
}

// The reduction is deterministic too: same seed, bit-identical samples at W_f = 1e-4.
TEST(PairTest, QuasiSteadyFaultLoopIsBitDeterministic) {
  TestOptions o;
  o.seed = 4;
  const PairTestResult a = run_pair_test(short_test_params(), faulted(1e-4), HealthState{}, o);
  const PairTestResult b = run_pair_test(short_test_params(), faulted(1e-4), HealthState{}, o);
  ASSERT_EQ(a.monitored.i_a.size(), b.monitored.i_a.size());
  EXPECT_EQ(0, std::memcmp(a.monitored.i_a.data(), b.monitored.i_a.data(), a.monitored.i_a.size() * sizeof(float)));
  EXPECT_EQ(a.monitored_truth.fault_current_rms_a, b.monitored_truth.fault_current_rms_a);
}

}  // namespace
}  // namespace phm::plant

namespace phm::plant {
namespace {

// The experimental exponential partition (kExponentialMri) against the reference (kArkodeErk on
// the full model), same seed and draws: the noise-free phase RMS of both actuators, at its
// default slow step, including the hardest case found (seed 22: a step load that nearly unloads
// the monitored actuator; there n = 2 was 3.6 % off). Feature-level agreement is not claimed
// (docs/plant-model.md). 1-s tests, fault on phase b.
TEST(PairTest, ExponentialMriMatchesTheReferenceOnThePhaseRms) {
  struct Case {
    std::uint64_t seed;
    double wf;
    FaultModel model;
  };
  for (const Case& c : {Case{22, 0.0, FaultModel::kInterTurn}, Case{22, 0.3, FaultModel::kInterTurn},
                        Case{45, 0.6, FaultModel::kInterTurn}, Case{46, 0.6, FaultModel::kPaperEq5}}) {
    TestOptions o;
    o.seed = c.seed;
    o.fault_model = c.model;
    o.solver.averaged = AveragedIntegrator::kArkodeErk;
    const PairTestResult ref = run_pair_test(default_params(), faulted(c.wf, 1), HealthState{}, o);
    o.solver.averaged = AveragedIntegrator::kExponentialMri;
    const PairTestResult r = run_pair_test(default_params(), faulted(c.wf, 1), HealthState{}, o);
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(r.monitored_truth.phase_current_rms_a[j] / ref.monitored_truth.phase_current_rms_a[j], 1.0, 1e-3)
          << "seed " << c.seed << " W_f " << c.wf;
      EXPECT_NEAR(r.opposing_truth.phase_current_rms_a[j] / ref.opposing_truth.phase_current_rms_a[j], 1.0, 1e-3)
          << "seed " << c.seed << " W_f " << c.wf;
    }
    EXPECT_GT(r.stats.erk_fallback_macro_steps, 0);  // the start from rest is outside the linear regime
    EXPECT_LT(r.stats.erk_fallback_macro_steps, 400);
  }
}

// Its fixed slow step converges: halving it changes the phase RMS by less than 0.1 % (seed 22,
// healthy and W_f = 0.3).
TEST(PairTest, ExponentialMriConvergesUnderSlowStepHalving) {
  for (double wf : {0.0, 0.3}) {
    TestOptions o;
    o.seed = 22;
    o.solver.averaged = AveragedIntegrator::kExponentialMri;
    const PairTestResult a = run_pair_test(default_params(), faulted(wf), HealthState{}, o);
    o.solver.mri_slow_steps_per_macro_step *= 2;
    const PairTestResult b = run_pair_test(default_params(), faulted(wf), HealthState{}, o);
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.monitored_truth.phase_current_rms_a[j] / b.monitored_truth.phase_current_rms_a[j], 1.0, 1e-3) << wf;
      EXPECT_NEAR(a.opposing_truth.phase_current_rms_a[j] / b.opposing_truth.phase_current_rms_a[j], 1.0, 1e-3) << wf;
    }
  }
}

// The exponential partition conserves energy like the reference: the audit (every power flow
// on the 10 kHz grid, all macro steps through MRIStep where the regime allows) closes within 1 %.
TEST(PairTest, ExponentialPartitionEnergyBalanceClosesWithinOnePercent) {
  TestOptions o;
  o.seed = 6;
  o.energy_audit = true;
  o.solver.averaged = AveragedIntegrator::kExponentialMri;
  const PairTestResult r = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
  ASSERT_TRUE(r.energy.has_value());
  EXPECT_LT(r.energy->residual_relative(), 0.01);
  EXPECT_LT(r.stats.erk_fallback_macro_steps, 200);  // most macro steps ran on the exponential partition
}

// The IMEX alternative (kArkImex: ARKStep, stiff linear couplings implicit with a dense direct
// solver) against the default, on the acquired phase RMS and the noise-free RMS of both
// actuators, healthy and faulted (docs/plant-model.md, "Implicit and IMEX integrators").
TEST(PairTest, ArkImexMatchesTheDefaultOnThePhaseRms) {
  const struct {
    std::uint64_t seed;
    double wf;
    bool full_jacobian;
    double rtol;
  } cases[] = {{2, 0.0, false, 1e-4}, {3, 0.6, false, 1e-4}, {3, 0.6, true, 1e-2}};
  for (const auto& c : cases) {
    TestOptions o;
    o.seed = c.seed;
    const PairTestResult a = run_pair_test(default_params(), faulted(c.wf), HealthState{}, o);
    o.solver.averaged = AveragedIntegrator::kArkImex;
    o.solver.imex_actuator_jacobian = c.full_jacobian;
    o.solver.rtol = c.rtol;
    const PairTestResult b = run_pair_test(default_params(), faulted(c.wf), HealthState{}, o);
    EXPECT_GT(b.stats.linear_setups, 0);
    EXPECT_GT(b.stats.jacobian_evals, 0);
    const std::vector<float>* pa[3] = {&a.monitored.i_a, &a.monitored.i_b, &a.monitored.i_c};
    const std::vector<float>* pb[3] = {&b.monitored.i_a, &b.monitored.i_b, &b.monitored.i_c};
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(b.monitored_truth.phase_current_rms_a[j] / a.monitored_truth.phase_current_rms_a[j], 1.0, 1e-3)
          << "seed " << c.seed << " phase " << j;
      EXPECT_NEAR(b.opposing_truth.phase_current_rms_a[j] / a.opposing_truth.phase_current_rms_a[j], 1.0, 1e-3)
          << "seed " << c.seed << " phase " << j;
      EXPECT_NEAR(rms(*pb[j]) / rms(*pa[j]), 1.0, 1e-3) << "seed " << c.seed << " phase " << j;
    }
  }
}

// Experiment kept selectable: fixed ERK steps before the acquisition window (7 per macro step,
// 71 us: 6 was measured unstable). The window itself is unchanged in method; the RMS must agree.
TEST(PairTest, FixedStepErkBeforeTheWindowKeepsThePhaseRms) {
  TestOptions o;
  o.seed = 4;
  const PairTestResult a = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
  o.solver.erk_fixed_steps_per_macro_step = 7;
  const PairTestResult b = run_pair_test(default_params(), faulted(0.3), HealthState{}, o);
  EXPECT_LT(b.stats.rhs_evals, a.stats.rhs_evals);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_NEAR(b.monitored_truth.phase_current_rms_a[j] / a.monitored_truth.phase_current_rms_a[j], 1.0, 1e-3);
}

}  // namespace
}  // namespace phm::plant
