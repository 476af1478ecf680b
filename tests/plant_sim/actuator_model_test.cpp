// Analytic checks of one actuator's equations: locked-rotor electrical step (tau = L/R), torque
// constant (Eq. 3), backlash dead band (Eq. 10), and the Eq. 4 thermal state.
#include <cmath>

#include <gtest/gtest.h>

#include "phm/plant_sim/actuator_model.hpp"
#include "phm/plant_sim/thermal.hpp"

namespace phm::plant {
namespace {

constexpr double kPi = 3.14159265358979323846;

ActuatorTestSpec bench_spec(const PlantParams& p, InverterLevel level = InverterLevel::kSwitching) {
  ActuatorTestSpec s;
  s.nominal = p;
  s.actual = p;
  s.inverter = level;  // switching: the RHS applies the held pole states, no controller inside
  s.ambient_temp_c = 20.0;
  s.initial_winding_temp_c = 20.0;
  s.noise_seed = 7;
  return s;
}

// Classical RK4 on the states in `active`; all others are held (locked rotor, fixed temperature...).
void rk4(const ActuatorModel& m, ActuatorState& x, double dt, int steps, std::initializer_list<Eigen::Index> active) {
  ActuatorState k1, k2, k3, k4, xt;
  auto f = [&](const ActuatorState& s, ActuatorState& d) {
    ActuatorState full;
    ASSERT_EQ(m.derivatives(s.data(), 0.0, full.data()), 0);
    d.setZero();
    for (Eigen::Index i : active) d[i] = full[i];
  };
  for (int n = 0; n < steps; ++n) {
    f(x, k1);
    xt = x + 0.5 * dt * k1;
    f(xt, k2);
    xt = x + 0.5 * dt * k2;
    f(xt, k3);
    xt = x + dt * k3;
    f(xt, k4);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
}

TEST(ActuatorModel, LockedRotorStepFollowsTimeConstantLdOverR) {
  PlantParams p = default_params();
  p.epu.dc_link_voltage_v = 10.0;  // keeps the final current at a bench value
  ActuatorModel m(bench_spec(p));
  m.set_pole_states({1.0, 0.0, 0.0});  // phase a at +2/3 eta Vdc, b and c at -1/3 (Eq. 1)
  ActuatorState x = m.initial_state();
  const double r = p.motor.phase_resistance_ohm;  // at 20 C = reference
  const double ld = p.motor.self_inductance_h - p.motor.mutual_inductance_h;
  const double tau = ld / r;
  const double i_final = (2.0 / 3.0) * p.epu.efficiency * p.epu.dc_link_voltage_v / r;
  const double dt = 1e-6;
  const int n_tau = static_cast<int>(std::lround(tau / dt));
  rk4(m, x, dt, n_tau, {kIa, kIb, kIf});
  EXPECT_NEAR(x[kIa] / i_final, 1.0 - std::exp(-1.0), 1e-4);
  EXPECT_NEAR(x[kIb], -0.5 * x[kIa], 1e-9);  // symmetric star, isolated neutral
  rk4(m, x, dt, 4 * n_tau, {kIa, kIb, kIf});
  EXPECT_NEAR(x[kIa] / i_final, 1.0 - std::exp(-5.0), 1e-4);
}

TEST(ActuatorModel, InterTurnLoopStepHasNoFaultCurrentWithoutFlux) {
  // With the rotor locked the shorted turns only see transformer coupling: di_f/dt follows the
  // phase current and decays with the loop's own time constant; at DC steady state i_f -> the
  // resistive divider value mu R i_a / (mu R + R_f).
  PlantParams p = default_params();
  p.epu.dc_link_voltage_v = 10.0;
  ActuatorTestSpec s = bench_spec(p);
  s.fault_model = FaultModel::kInterTurn;
  s.health.fault_ratio = {0.3, 0.0, 0.0};
  ActuatorModel m(s);
  m.set_pole_states({1.0, 0.0, 0.0});
  ActuatorState x = m.initial_state();
  rk4(m, x, 1e-6, 60000, {kIa, kIb, kIf});
  const double mu_r = 0.3 * p.motor.phase_resistance_ohm;
  EXPECT_NEAR(x[kIf], x[kIa] * mu_r / (mu_r + p.fault.inter_turn_resistance_ohm), 1e-3 * std::abs(x[kIa]));
}

TEST(ActuatorModel, TorqueIsThreeHalvesPolePairsFluxTimesIq) {
  PlantParams p = default_params();
  p.motor.flux_5th_harmonic = 0.0;
  ActuatorModel m(bench_spec(p));
  const double kt = torque_constant_nm_per_a(p);
  for (double theta_e : {0.0, 0.7, 2.1, 4.0}) {
    for (double iq : {-8.0, 3.0, 12.5}) {
      ActuatorState x = m.initial_state();
      // Put the rotor at theta_e: theta_m = tau (defl + theta_s).
      x[kThetaS] = theta_e / p.motor.pole_pairs / p.gearbox.ratio - x[kDefl];
      const double th = m.electrical_angle(x.data());
      x[kIa] = -iq * std::sin(th);
      x[kIb] = -iq * std::sin(th - 2 * kPi / 3);
      EXPECT_NEAR(m.motor_torque_nm(x.data()), kt * iq, 1e-9 * kt * std::abs(iq));
    }
  }
}

TEST(ActuatorModel, FifthHarmonicFluxRipplesTorqueWithZeroMean) {
  const PlantParams p = default_params();
  ActuatorModel m(bench_spec(p));
  const double kt = torque_constant_nm_per_a(p), iq = 6.0;
  double sum = 0, tmin = 1e9, tmax = -1e9;
  const int n = 720;
  for (int k = 0; k < n; ++k) {
    ActuatorState x = m.initial_state();
    x[kThetaS] = (2 * kPi * k / n) / p.motor.pole_pairs / p.gearbox.ratio - x[kDefl];
    const double th = m.electrical_angle(x.data());
    x[kIa] = -iq * std::sin(th);
    x[kIb] = -iq * std::sin(th - 2 * kPi / 3);
    const double t = m.motor_torque_nm(x.data());
    sum += t;
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  EXPECT_NEAR(sum / n, kt * iq, 1e-9);
  EXPECT_GT(tmax - tmin, 0.05 * kt * iq);  // 6th-harmonic ripple of 5 h5 = 5 % amplitude
}

TEST(ActuatorModel, BacklashTransmitsNoTorqueInsideTheDeadBand) {
  const PlantParams p = default_params();
  ActuatorModel m(bench_spec(p));
  const double jscrew = p.screw.inertia_kgm2 + p.screw.rod_mass_kg * std::pow(p.screw.lead_m / (2 * kPi), 2);
  const double eps = p.backlash.smoothing_rad;
  auto screw_torque = [&](double defl) {
    ActuatorState x = m.initial_state();
    x[kDefl] = defl;
    ActuatorState d;
    EXPECT_EQ(m.derivatives(x.data(), 0.0, d.data()), 0);
    return d[kOmegaS] * jscrew;  // zero speed: no friction, no damping, no efficiency term
  };
  // Inside the band (beyond the smoothing width) nothing is transmitted.
  for (double f : {-0.9, -0.5, 0.0, 0.5, 0.9})
    EXPECT_LT(std::abs(screw_torque(f * p.backlash.b_max_rad)), 1e-3 * p.backlash.stiffness_nm_per_rad * eps);
  // Outside: k (delta - b) on both sides (Eq. 10).
  const double delta = 2e-5;
  EXPECT_NEAR(screw_torque(p.backlash.b_max_rad + delta), p.backlash.stiffness_nm_per_rad * delta,
              0.02 * p.backlash.stiffness_nm_per_rad * delta);
  EXPECT_NEAR(screw_torque(p.backlash.b_min_rad - delta), -p.backlash.stiffness_nm_per_rad * delta,
              0.02 * p.backlash.stiffness_nm_per_rad * delta);
  // Measured dead band: where |T| < 1 % of k x 10 eps, scanning the deflection.
  double lo = 0, hi = 0;
  for (double d = -2e-3; d <= 2e-3; d += 1e-7) {
    if (std::abs(screw_torque(d)) < 0.01 * p.backlash.stiffness_nm_per_rad * 10 * eps) {
      if (lo == 0) lo = d;
      hi = d;
    }
  }
  EXPECT_NEAR(hi - lo, p.backlash.b_max_rad - p.backlash.b_min_rad, 4 * eps);
}

TEST(ActuatorModel, WindingTemperatureStateFollowsEq4FirstOrderResponse) {
  const PlantParams p = default_params();
  ActuatorModel m(bench_spec(p));
  ActuatorState x = m.initial_state();
  x[kIa] = 10.0;  // DC currents held: copper loss (i_a^2 + i_b^2 + i_c^2) R(T)
  x[kIb] = -10.0;
  const double duration = 300.0;
  rk4(m, x, 0.05, static_cast<int>(duration / 0.05), {kDeltaTemp});
  const double i_rms_equiv = std::sqrt((100.0 + 100.0) / 3.0);
  const SegmentThermalResult r = segment_winding_temperature(p, duration, 20.0, i_rms_equiv, 20.0);
  EXPECT_NEAR(m.winding_temp_c(x.data()), r.final_winding_temp_c, 1e-6);
}

TEST(ActuatorModel, RejectsTwoFaultedPhasesForTheInterTurnModel) {
  ActuatorTestSpec s = bench_spec(default_params());
  s.fault_model = FaultModel::kInterTurn;
  s.health.fault_ratio = {0.1, 0.2, 0.0};
  EXPECT_THROW(ActuatorModel m(s), std::invalid_argument);
  s.fault_model = FaultModel::kPaperEq5;
  EXPECT_NO_THROW(ActuatorModel m(s));
}

}  // namespace
}  // namespace phm::plant
