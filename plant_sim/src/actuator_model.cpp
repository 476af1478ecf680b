// Problem solved: the continuous dynamics and the digital controller of one EMA (paper §3).
//
// Electrical network (Eq. 1, 2, 5). The EPU applies pole voltages u_j = eta_EPU V_dc q_j,
// q_j in {0,1} (switching) or the duty d_j in [0,1] (averaged). Eq. 1 is the phase voltage of a
// balanced star; with an isolated neutral and an unbalanced (faulted) winding the neutral
// floats, so we eliminate it exactly: only the line-line differences u_a - u_c, u_b - u_c (which
// Eq. 1 reproduces exactly) enter, and i_c = -i_a - i_b. Windings w carry currents
// I_w = C [i_a i_b i_f]^T and obey v_w = R_w(T) I_w + L_w dI_w/dt + e_w, e_w = s_w dlambda/dt.
//  - Eq. 5 (paper): windings a,b,c, R_w = w R, s_w = w, L_w,ij = sqrt(w_i w_j) L_ij
//    (the printed matrix has w_f,b on L_aa: a typo, w_f,a is used).
//  - inter-turn: phase p split into (1-mu)N healthy and mu N shorted turns, mu = W_f; the shorted
//    part carries i_p - i_f and is bridged by R_f: v_short = R_f i_f (one more state, i_f).
// The constraint rows A = [line-line; fault loop] give (A L_w C) di/dt = b - A (R I + e).
// Torque (Eq. 3, energy-consistent abc form): T = Z_p sum_w s_w I_w dlambda_phase(w)/dtheta_e;
// with sinusoidal flux this is 3/2 Z_p Lambda i_q.
// Thermal (Eq. 4): C_th dtheta/dt = sum R_w(T) I_w^2 + R_f i_f^2 - H_th theta,
// R(T) = R_20 (1 + alpha (T - 20 C)).
// Mechanics: gearbox Eq. 8 with friction Eq. 9, elasto-backlash Eq. 10 between the gearbox output
// and the screw, roller screw Eq. 11 with friction Eq. 12 carrying the rod (x = theta_s p/2pi)
// loaded by its surface attachment F_s (Eq. 13 lives outside, in the pair/co-sim systems).
// Discontinuities: Coulomb sign -> w/sqrt(w^2+eps^2) (stick-slip regularisation); the Eq. 10
// dead zone -> exact outside +/- smoothing_rad of each contact corner, C1 quadratic blend inside; efficiencies act on the power-flow
// direction so that backdriving never creates energy; PWM edges and controller samples are
// integrator stop points (see pair_system.cpp).
//
// Units: SI throughout (A, V, rad, rad/s, N, m, K).

#include "phm/plant_sim/actuator_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace phm::plant {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kSin120 = 0.86602540378443864676;  // sin(2 pi / 3)

inline double smooth_sign(double w, double eps) { return w / std::sqrt(w * w + eps * eps); }
// Smoothed ramp max(u, 0): exactly 0 below -eps and u above +eps, a C1 quadratic blend in
// between; its slope and its antiderivative (for the backlash spring energy).
inline double ramp(double u, double eps) {
  if (u <= -eps) return 0.0;
  if (u >= eps) return u;
  return (u + eps) * (u + eps) / (4.0 * eps);
}
inline double ramp_slope(double u, double eps) {
  if (u <= -eps) return 0.0;
  if (u >= eps) return 1.0;
  return (u + eps) / (2.0 * eps);
}
inline double ramp_integral(double u, double eps) {
  if (u <= -eps) return 0.0;
  if (u >= eps) return 0.5 * u * u + eps * eps / 6.0;
  return (u + eps) * (u + eps) * (u + eps) / (12.0 * eps);
}
// Eq. 9 / Eq. 12 Coulomb + Stribeck part: min(T_S, T_D + 1/(X_F |w|)) with a smooth sign.
inline double stribeck_friction(double w, double ts, double td, double xf, double eps) {
  const double aw = std::abs(w);
  const double level = (xf * aw > 1e-12) ? std::min(ts, td + 1.0 / (xf * aw)) : ts;
  return smooth_sign(w, eps) * level;
}
// sin and cos of (a - phi_j) for phi = 0, 2pi/3, -2pi/3 from sin a, cos a.
inline void three_phase(double s, double c, Vec3& sn, Vec3& cs) {
  sn = Vec3(s, s * -0.5 - c * kSin120, s * -0.5 + c * kSin120);
  cs = Vec3(c, c * -0.5 + s * kSin120, c * -0.5 - s * kSin120);
}
inline double filter_alpha(double cutoff_hz, double dt) { return 1.0 - std::exp(-kTwoPi * cutoff_hz * dt); }

}  // namespace

struct ActuatorModel::Electrical {
  Eigen::Vector4d iw = Eigen::Vector4d::Zero();
  Eigen::Vector4d r = Eigen::Vector4d::Zero();
  Vec3 dlam = Vec3::Zero();
  double torque = 0.0;
  Vec3 pole_u = Vec3::Zero();
  Eigen::Vector3d di = Eigen::Vector3d::Zero();
  double copper_w = 0.0;
  double i_f = 0.0;  // shorted-loop current (state, or its quasi-steady value)
  double xi_d_dot = 0.0, xi_q_dot = 0.0;
};

ActuatorModel::ActuatorModel(const ActuatorTestSpec& spec)
    : spec_(spec),
      noise_outer_(spec.noise_seed, spec.noise_method),
      noise_adc_(spec.noise_seed ^ 0x9E3779B97F4A7C15ull, spec.noise_method),
      noise_acq_i_(spec.noise_seed ^ 0xC2B2AE3D27D4EB4Full, spec.noise_method),
      noise_acq_v_(spec.noise_seed ^ 0x165667B19E3779F9ull, spec.noise_method) {
  const PlantParams& p = spec_.actual;
  const PlantParams& n = spec_.nominal;
  const HealthState& h = spec_.health;
  for (double w : h.fault_ratio) {
    if (!(w >= 0.0 && w < 1.0)) throw std::invalid_argument("fault_ratio must be in [0, 1)");
  }
  if (!(h.magnet_health > 0.0 && h.magnet_health <= 1.5))
    throw std::invalid_argument("magnet_health must be in (0, 1.5]");
  if (!(h.efficiency_factor > 0.0 && h.efficiency_factor <= 1.2))
    throw std::invalid_argument("efficiency_factor must be in (0, 1.2]");

  pole_pairs_ = p.motor.pole_pairs;
  flux_ = p.motor.pm_flux_linkage_wb * h.magnet_health;
  h5_ = p.motor.flux_5th_harmonic;
  alpha_cu_ = p.motor.resistance_temp_coeff_per_k;
  t_ref_ = p.motor.reference_temp_c;
  ambient_c_ = spec_.ambient_temp_c;
  vdc_ = p.epu.dc_link_voltage_v;
  eta_epu_ = p.epu.efficiency;
  lead_over_2pi_ = p.screw.lead_m / kTwoPi;
  gear_ratio_ = p.gearbox.ratio;
  j_motor_ = p.motor.rotor_inertia_kgm2 + p.gearbox.inertia_kgm2;
  j_screw_ = p.screw.inertia_kgm2 + p.screw.rod_mass_kg * lead_over_2pi_ * lead_over_2pi_;

  // Temperature laws (gearbox and screw at ambient over a 1 s test).
  const double dt_cold = p.motor.reference_temp_c - ambient_c_;
  eta_gb_ = std::clamp(p.gearbox.efficiency - p.gearbox.efficiency_temp_coeff_per_k * dt_cold, 0.5, 0.995);
  eta_rs_ = std::clamp(p.screw.efficiency * h.efficiency_factor, 0.05, 0.995);
  const double f_gb = std::max(0.2, 1.0 + p.gearbox.friction_temp_coeff_per_k * dt_cold);
  const double f_rs = std::max(0.2, 1.0 + p.screw.friction_temp_coeff_per_k * dt_cold);
  fr_gb_s_ = p.gearbox.static_friction_nm * f_gb;
  fr_gb_d_ = std::min(p.gearbox.dynamic_friction_nm * f_gb, fr_gb_s_);
  fr_gb_x_ = p.gearbox.stribeck_scale;
  fr_gb_c_ = p.gearbox.quadratic_friction_nm_s2 * f_gb;
  eps_gb_ = p.gearbox.sign_regularization_rad_s;
  fr_rs_s_ = p.screw.static_friction_nm * f_rs;
  fr_rs_d_ = std::min(p.screw.dynamic_friction_nm * f_rs, fr_rs_s_);
  fr_rs_x_ = p.screw.stribeck_scale;
  fr_rs_c_ = p.screw.viscous_friction_nms * f_rs;
  eps_rs_ = p.screw.sign_regularization_rad_s;
  bl_center_ = 0.5 * (p.backlash.b_min_rad + p.backlash.b_max_rad);
  bl_half_ = 0.5 * (p.backlash.b_max_rad - p.backlash.b_min_rad);
  bl_k_ = p.backlash.stiffness_nm_per_rad;
  bl_c_ = p.backlash.damping_nms_per_rad;
  bl_eps_ = p.backlash.smoothing_rad;
  h_th_ = p.thermal.conductance_w_per_k;
  c_th_ = p.thermal.capacitance_j_per_k;
  tau_i_ = 1.0 / (kTwoPi * p.sensors.current_filter_hz);
  tau_v_ = 1.0 / (kTwoPi * p.sensors.voltage_filter_hz);

  // Electrical network.
  const double ls = p.motor.self_inductance_h;
  const double m = p.motor.mutual_inductance_h;
  const double r20 = p.motor.phase_resistance_ohm;
  Eigen::Matrix3d lph;
  lph << ls, m, m, m, ls, m, m, m, ls;
  int n_faulted = 0;
  for (int j = 0; j < 3; ++j) n_faulted += h.fault_ratio[j] > 0.0 ? 1 : 0;
  inter_turn_ = spec_.fault_model == FaultModel::kInterTurn && n_faulted > 0;
  if (inter_turn_ && n_faulted > 1)
    throw std::invalid_argument("the inter-turn fault model supports one faulted phase");
  fault_r_ = p.fault.inter_turn_resistance_ohm;
  winding_map_.setZero();
  winding_map_(0, 0) = 1.0;
  winding_map_(1, 1) = 1.0;
  winding_map_(2, 0) = -1.0;
  winding_map_(2, 1) = -1.0;
  winding_l_.setZero();
  winding_r20_.setZero();
  flux_share_.setZero();
  if (!inter_turn_) {
    // Eq. 5 (healthy when all w = 1).
    Vec3 w;
    for (int j = 0; j < 3; ++j) w[j] = 1.0 - h.fault_ratio[j];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) winding_l_(i, j) = std::sqrt(w[i] * w[j]) * lph(i, j);
      winding_r20_[i] = w[i] * r20;
      flux_share_[i] = w[i];
      winding_phase_[i] = i;
    }
  } else {
    int fp = 0;
    for (int j = 0; j < 3; ++j)
      if (h.fault_ratio[j] > 0.0) fp = j;
    faulted_phase_ = fp;
    const double mu = h.fault_ratio[fp];
    const double lm = -2.0 * m;  // magnetising part of the self inductance
    const double lls = ls - lm;  // leakage part
    if (lls <= 0.0) throw std::invalid_argument("self inductance must exceed -2 x mutual inductance");
    winding_l_.topLeftCorner<3, 3>() = lph;
    winding_l_(fp, fp) = (1 - mu) * (1 - mu) * lm + (1 - mu) * lls;
    winding_l_(3, 3) = mu * mu * lm + mu * lls;
    winding_l_(fp, 3) = winding_l_(3, fp) = mu * (1 - mu) * lm;
    for (int j = 0; j < 3; ++j) {
      if (j == fp) continue;
      winding_l_(fp, j) = winding_l_(j, fp) = (1 - mu) * m;
      winding_l_(3, j) = winding_l_(j, 3) = mu * m;
    }
    for (int j = 0; j < 3; ++j) {
      winding_r20_[j] = r20;
      flux_share_[j] = 1.0;
      winding_phase_[j] = j;
    }
    winding_r20_[fp] = (1 - mu) * r20;
    winding_r20_[3] = mu * r20;
    flux_share_[fp] = 1 - mu;
    flux_share_[3] = mu;
    winding_phase_[3] = fp;
    winding_map_.row(3) = winding_map_.row(fp);
    winding_map_(3, 2) = -1.0;
  }
  // A: rows (phase a - phase c), (phase b - phase c) of the phase sums, and the fault loop.
  Eigen::Matrix<double, 3, 4> phase_sum = Eigen::Matrix<double, 3, 4>::Zero();
  for (int j = 0; j < 3; ++j) phase_sum(j, j) = 1.0;
  if (inter_turn_) phase_sum(faulted_phase_, 3) = 1.0;
  constraint_.setZero();
  constraint_.row(0) = phase_sum.row(0) - phase_sum.row(2);
  constraint_.row(1) = phase_sum.row(1) - phase_sum.row(2);
  if (inter_turn_) constraint_(2, 3) = 1.0;
  Eigen::Matrix3d network = constraint_ * winding_l_ * winding_map_;
  if (!inter_turn_) network.row(2) << 0.0, 0.0, 1.0;
  // Constant over a test and solved at every RHS evaluation: keep its inverse (formed once from
  // the LU factors; the matrix is well conditioned, cond < 1e3 for W_f <= 0.9).
  network_inv_ = network.partialPivLu().inverse();
  network_ = network;
  // Singular perturbation of a very fast shorted-turn loop (SolverOptions): every averaged integrator but the
  // full-model references kArkodeErk and kCvodeBdf.
  // Averaged level only. At the switching level i_f jumps with every PWM edge (transformer
  // coupling) and relaxes over tau_f: with 6 edges per carrier period the quasi-steady i_f RMS
  // was measured 6 % off at W_f = 1e-4 (phase currents 1e-6 relative), so it keeps the full loop.
  const double qss_below = spec_.inverter == InverterLevel::kAveraged ? spec_.solver.quasi_steady_fault_loop_below_s
                                                                      : 0.0;
  qss_fault_ = inter_turn_ &&
               (spec_.solver.averaged == AveragedIntegrator::kAuto ||
                spec_.solver.averaged == AveragedIntegrator::kExponentialMri ||
                spec_.solver.averaged == AveragedIntegrator::kArkImex ||
                spec_.solver.averaged == AveragedIntegrator::kExponentialRk) &&
               fault_loop_time_constant_s() < qss_below;

  // Controller design on the nominal parameters.
  ratio_rad_per_m_ = transmission_ratio_rad_per_m(n);
  h_ = 1.0 / n.control.outer_loop_rate_hz;
  pwm_period_ = 1.0 / n.epu.pwm_frequency_hz;
  ld_nom_ = n.motor.self_inductance_h - n.motor.mutual_inductance_h;
  flux_nom_ = n.motor.pm_flux_linkage_wb;
  kt_nom_ = torque_constant_nm_per_a(n);
  const double wc = kTwoPi * n.control.current_bandwidth_hz;
  kp_i_ = wc * ld_nom_;
  ki_i_ = wc * n.motor.phase_resistance_ohm;
  v_max_ = 0.98 * 0.5 * n.epu.dc_link_voltage_v;
  const double lo = n.screw.lead_m / (kTwoPi * n.gearbox.ratio);
  const double j_eq = n.motor.rotor_inertia_kgm2 + n.gearbox.inertia_kgm2 +
                      (n.screw.inertia_kgm2 + n.screw.rod_mass_kg * lead_over_2pi_ * lead_over_2pi_) /
                          (n.gearbox.ratio * n.gearbox.ratio) +
                      0.5 * n.surface.mass_kg * lo * lo;
  const double ws = kTwoPi * n.control.speed_bandwidth_hz;
  kp_w_ = j_eq * ws / kt_nom_;
  ki_w_ = kp_w_ * n.control.speed_integral_ratio * ws;
  i_max_ = n.motor.max_current_a;
  kp_x_ = kTwoPi * n.control.position_bandwidth_hz;
  const double wf = kTwoPi * n.control.force_bandwidth_hz;
  const double k_eff = 0.5 * n.surface.stiffness_n_per_m;
  kp_f_ = wf * ratio_rad_per_m_ / k_eff;
  ki_f_ = kp_f_ * n.control.force_integral_ratio * wf;
  k_ff_ = n.control.force_fighting_gain * kp_f_;
  speed_alpha_ = filter_alpha(n.sensors.speed_filter_hz, h_);
  lvdt_alpha_ = filter_alpha(n.sensors.lvdt_filter_hz, h_);
  force_alpha_ = filter_alpha(n.sensors.force_filter_hz, h_);

  window_.sample_rate_hz = n.sensors.acquisition_rate_hz;
  window_.start_time_s = n.test.acquisition_start_s;
  const auto n_window = static_cast<std::size_t>(
      std::max(0.0, std::ceil((n.test.duration_s - n.test.acquisition_start_s) * n.sensors.acquisition_rate_hz)) + 1.0);
  for (std::vector<float>* v :
       {&window_.i_a, &window_.i_b, &window_.i_c, &window_.ihat_a, &window_.ihat_b, &window_.ihat_c})
    v->reserve(n_window);
  if (spec_.voltage_sensors)
    for (std::vector<float>* v : {&window_.v_a, &window_.v_b, &window_.v_c}) v->reserve(n_window);
}

ActuatorState ActuatorModel::initial_state() const {
  ActuatorState x = ActuatorState::Zero();
  x[kThetaS] = spec_.nominal.test.initial_rod_position_m / lead_over_2pi_;
  x[kDefl] = bl_center_;
  x[kDeltaTemp] = spec_.initial_winding_temp_c - ambient_c_;
  return x;
}

double ActuatorModel::fault_loop_time_constant_s() const {
  if (!inter_turn_) return std::numeric_limits<double>::infinity();
  return winding_l_(3, 3) / (winding_r20_[3] + fault_r_);
}

ActuatorState ActuatorModel::absolute_tolerances() const {
  ActuatorState a;
  a[kIa] = a[kIb] = a[kIf] = 1e-5;
  a[kDefl] = 1e-9;
  a[kOmegaM] = 1e-5;
  a[kThetaS] = 1e-8;
  a[kOmegaS] = 1e-6;
  a[kDeltaTemp] = 1e-6;
  a[kSensIa] = a[kSensIb] = a[kSensIc] = 1e-5;
  a[kXiD] = a[kXiQ] = 1e-5;
  a[kSensVa] = a[kSensVb] = a[kSensVc] = 1e-4;
  return a * spec_.solver.atol_scale;
}

double ActuatorModel::position_command_m(double t) const {
  const TestProfileParams& tp = spec_.nominal.test;
  const double rate = tp.monitored_speed_fraction * spec_.nominal.motor.max_speed_rad_s / ratio_rad_per_m_;
  return tp.initial_rod_position_m + rate * std::clamp(t, 0.0, tp.duration_s);
}

double ActuatorModel::force_command_n(double t) const {
  const TestProfileParams& tp = spec_.nominal.test;
  const double full = tp.opposing_force_fraction * spec_.nominal.screw.nominal_force_n;
  // Pushes against the monitored actuator's motion (which is towards +x).
  return -full * std::clamp(t / tp.force_ramp_time_s, 0.0, 1.0);
}

Vec3 ActuatorModel::pole_duty_averaged(const double* x, const Vec3& sn, const Vec3& cs, double& vd_unsat,
                                       double& vq_unsat, double& vd, double& vq, double& ed,
                                       double& eq) const noexcept {
  // Continuous (analog-equivalent) d-q PI on the filtered current feedback, Park transforms
  // on the rotor angle (sn, cs: sin and cos of theta_e - phi_j), EMF/cross-coupling feed-forward
  // on the held speed estimate.
  const Vec3 is(x[kSensIa], x[kSensIb], x[kSensIc]);
  const double id = (2.0 / 3.0) * cs.dot(is);
  const double iq = -(2.0 / 3.0) * sn.dot(is);
  ed = id_ref_ - id;
  eq = iq_ref_ - iq;
  const double we = pole_pairs_ * speed_est_;
  vd_unsat = kp_i_ * ed + x[kXiD] - we * ld_nom_ * iq_ref_;
  vq_unsat = kp_i_ * eq + x[kXiQ] + we * (flux_nom_ + ld_nom_ * id_ref_);
  const double mag = std::sqrt(vd_unsat * vd_unsat + vq_unsat * vq_unsat);
  const double scale = mag > v_max_ ? v_max_ / mag : 1.0;
  vd = vd_unsat * scale;
  vq = vq_unsat * scale;
  Vec3 duty;
  for (int j = 0; j < 3; ++j) {
    const double v = vd * cs[j] - vq * sn[j];
    const double mod = std::clamp(v / (0.5 * vdc_), -1.0, 1.0);  // bipolar carrier in [-1, 1]
    duty[j] = 0.5 * (mod + 1.0);
  }
  return duty;
}

void ActuatorModel::evaluate_electrical(const double* x, Electrical& e) const noexcept {
  const double th = electrical_angle(x);
  const double we = pole_pairs_ * x[kOmegaM];
  Vec3 sn, cs, sn5, cs5;
  const double s1 = std::sin(th), c1 = std::cos(th);
  three_phase(s1, c1, sn, cs);
  // 5 (theta - phi_j) = 5 theta - 5 phi_j, and -5 phi_j = +phi_j (mod 2 pi): sequence reversed.
  // sin 5x and cos 5x by the multiple-angle polynomials (one sincos per evaluation).
  const double s5 = s1 * (16.0 * s1 * s1 * s1 * s1 - 20.0 * s1 * s1 + 5.0);
  const double c5 = c1 * (16.0 * c1 * c1 * c1 * c1 - 20.0 * c1 * c1 + 5.0);
  three_phase(s5, c5, sn5, cs5);
  std::swap(sn5[1], sn5[2]);
  e.dlam = -flux_ * (sn + 5.0 * h5_ * sn5);  // d lambda_j / d theta_e (Eq. 2 flux shape)

  const Eigen::Vector3d xi(x[kIa], x[kIb], qss_fault_ ? 0.0 : x[kIf]);
  e.iw = winding_map_ * xi;
  const double temp = ambient_c_ + x[kDeltaTemp];
  e.r = winding_r20_ * (1.0 + alpha_cu_ * (temp - t_ref_));
  Eigen::Vector4d ew;
  for (int w = 0; w < 4; ++w) ew[w] = flux_share_[w] * e.dlam[winding_phase_[w]] * we;

  Vec3 duty;
  if (spec_.inverter == InverterLevel::kAveraged) {
    double vdu, vqu, vd, vq, ed, eq;
    duty = pole_duty_averaged(x, sn, cs, vdu, vqu, vd, vq, ed, eq);
    e.xi_d_dot = ki_i_ * ed + (ki_i_ / kp_i_) * (vd - vdu);  // back-calculation anti-windup
    e.xi_q_dot = ki_i_ * eq + (ki_i_ / kp_i_) * (vq - vqu);
  } else {
    duty = Vec3(pole_q_[0], pole_q_[1], pole_q_[2]);
    e.xi_d_dot = e.xi_q_dot = 0.0;
  }
  e.pole_u = eta_epu_ * vdc_ * duty;  // Eq. 1 (pole voltages; line-line exact)

  const Eigen::Vector4d drop = e.r.cwiseProduct(e.iw) + ew;
  Eigen::Vector3d rhs;
  rhs[0] = e.pole_u[0] - e.pole_u[2];
  rhs[1] = e.pole_u[1] - e.pole_u[2];
  rhs[2] = inter_turn_ ? fault_r_ * xi[2] : 0.0;
  rhs -= constraint_ * drop;
  if (qss_fault_) {
    // Quasi-steady shorted loop (tau_f far below every time scale the integrator resolves):
    // drop the L di_f/dt terms (the loop's own L_ff di_f/dt, O(mu tau_f omega) relative, and
    // its O(mu^2) coupling into the line-line rows) and solve N[:, 0:2] [di_a, di_b] = rhs(i_f),
    // i.e. [N_0 N_1 -k] [di_a di_b i_f]^T = rhs(0) with k = d rhs / d i_f.
    Eigen::Vector3d k = -(constraint_ * e.r.cwiseProduct(winding_map_.col(2)));
    k[2] += fault_r_;
    Eigen::Matrix3d mq;
    mq.col(0) = network_.col(0);
    mq.col(1) = network_.col(1);
    mq.col(2) = -k;
    const Eigen::Vector3d sol = mq.inverse() * rhs;
    e.di = Eigen::Vector3d(sol[0], sol[1], 0.0);
    e.i_f = sol[2];
    e.iw += winding_map_.col(2) * e.i_f;
  } else {
    e.di = network_inv_ * rhs;
    e.i_f = inter_turn_ ? x[kIf] : 0.0;
  }
  double torque = 0.0;
  for (int w = 0; w < 4; ++w) torque += flux_share_[w] * e.dlam[winding_phase_[w]] * e.iw[w];
  e.torque = pole_pairs_ * torque;  // Eq. 3
  e.copper_w = e.r.dot(e.iw.cwiseProduct(e.iw)) + (inter_turn_ ? fault_r_ * e.i_f * e.i_f : 0.0);
}

int ActuatorModel::fast_linear_regime(const double* x) const noexcept {
  // The exponential fast partition (PlantSystem, kExponentialMri) holds J fixed over a regime:
  // J is exact while the couplings it contains are linear, i.e. with the averaged current PI
  // unsaturated (no voltage-vector or duty limit), the backlash in one piece of its dead zone
  // (outside the C1 corners) and the screw's power flow in one direction (eta_rs acts on
  // sgn(T_rs) sgn(w_s)). Near zero speed the stick-slip regularisation (slope T_S / eps) would
  // leave a stiff term in the slow partition, so those states are outside the regime too.
  if (spec_.inverter != InverterLevel::kAveraged) return -1;
  if (!(std::abs(x[kOmegaM]) > 20.0 * eps_gb_) || !(std::abs(x[kOmegaS]) > 20.0 * eps_rs_)) return -1;
  if (current_loop_saturated(x)) return -1;
  const double d = x[kDefl] - bl_center_;
  int contact = 0;
  if (d > bl_half_ + 2.0 * bl_eps_)
    contact = 1;
  else if (d < -bl_half_ - 2.0 * bl_eps_)
    contact = -1;
  else if (!(std::abs(d) < bl_half_ - 2.0 * bl_eps_))
    return -1;
  int forward = 0;
  if (contact != 0) {
    const double dd = x[kOmegaM] / gear_ratio_ - x[kOmegaS];
    const double t_rs = bl_k_ * (contact > 0 ? d - bl_half_ : d + bl_half_) + bl_c_ * dd;
    if (!(t_rs * contact > 0.0)) return -1;
    forward = (t_rs > 0.0) == (x[kOmegaS] > 0.0) ? 1 : 0;
  }
  return (contact + 1) + 3 * forward;
}

bool ActuatorModel::current_loop_saturated(const double* x) const noexcept {
  if (spec_.inverter != InverterLevel::kAveraged) return false;
  const double th = electrical_angle(x);
  Vec3 sn, cs;
  three_phase(std::sin(th), std::cos(th), sn, cs);
  double vdu, vqu, vd, vq, ed, eq;
  (void)pole_duty_averaged(x, sn, cs, vdu, vqu, vd, vq, ed, eq);
  if (!(vdu * vdu + vqu * vqu < 0.999 * v_max_ * v_max_)) return true;
  for (int j = 0; j < 3; ++j)
    if (!(std::abs(vd * cs[j] - vq * sn[j]) < 0.999 * 0.5 * vdc_)) return true;
  return false;
}

int ActuatorModel::nearest_linear_regime(const double* x) const noexcept {
  const int exact = fast_linear_regime(x);
  if (exact >= 0) return exact;
  const double d = x[kDefl] - bl_center_;
  const int contact = std::abs(d) < bl_half_ ? 0 : (d > 0 ? 1 : -1);
  int forward = 0;
  if (contact != 0) {
    const double dd = x[kOmegaM] / gear_ratio_ - x[kOmegaS];
    const double t_rs = bl_k_ * (contact > 0 ? d - bl_half_ : d + bl_half_) + bl_c_ * dd;
    forward = t_rs * contact > 0.0 && (t_rs > 0.0) == (x[kOmegaS] > 0.0) ? 1 : 0;
  }
  return (contact + 1) + 3 * forward;
}

void ActuatorModel::project_algebraic_states(double* x) const noexcept {
  if (!qss_fault_) return;
  Electrical e;
  evaluate_electrical(x, e);
  x[kIf] = e.i_f;
}

double ActuatorModel::motor_torque_nm(const double* x) const {
  Electrical e;
  evaluate_electrical(x, e);
  return e.torque;
}

int ActuatorModel::derivatives(const double* x, double rod_force_n, double* dx) const noexcept {
  Electrical e;
  evaluate_electrical(x, e);
  const double wm = x[kOmegaM], wsc = x[kOmegaS];
  // Eq. 10 on d = defl - centre: T_rs = k s(d) + c s'(d) d', s the dead zone with C1 corners.
  const double d = x[kDefl] - bl_center_;
  const double dd = wm / gear_ratio_ - wsc;
  const double s = ramp(d - bl_half_, bl_eps_) - ramp(-d - bl_half_, bl_eps_);
  const double s_slope = ramp_slope(d - bl_half_, bl_eps_) + ramp_slope(-d - bl_half_, bl_eps_);
  const double t_rs = bl_k_ * s + bl_c_ * s_slope * dd;
  // Eq. 8 with Eq. 9; eta_gb acts on the motor torque in the direction of the power flow.
  const double t_em_out = e.torque - (1.0 - eta_gb_) * std::abs(e.torque) * smooth_sign(wm, eps_gb_);
  const double t_fr_gb = stribeck_friction(wm, fr_gb_s_, fr_gb_d_, fr_gb_x_, eps_gb_) + fr_gb_c_ * wm * std::abs(wm);
  const double dwm = (t_em_out - t_rs / gear_ratio_ - t_fr_gb) / j_motor_;
  // Eq. 11 with Eq. 12.
  const double t_rs_out = t_rs - (1.0 - eta_rs_) * std::abs(t_rs) * smooth_sign(wsc, eps_rs_);
  const double t_fr_rs = stribeck_friction(wsc, fr_rs_s_, fr_rs_d_, fr_rs_x_, eps_rs_) + fr_rs_c_ * wsc;
  const double dws = (t_rs_out - rod_force_n * lead_over_2pi_ - t_fr_rs) / j_screw_;

  dx[kIa] = e.di[0];
  dx[kIb] = e.di[1];
  dx[kIf] = e.di[2];
  dx[kDefl] = dd;
  dx[kOmegaM] = dwm;
  dx[kThetaS] = wsc;
  dx[kOmegaS] = dws;
  dx[kDeltaTemp] = (e.copper_w - h_th_ * x[kDeltaTemp]) / c_th_;  // Eq. 4
  const double ic = -x[kIa] - x[kIb];
  dx[kSensIa] = (x[kIa] - x[kSensIa]) / tau_i_;
  dx[kSensIb] = (x[kIb] - x[kSensIb]) / tau_i_;
  dx[kSensIc] = (ic - x[kSensIc]) / tau_i_;
  dx[kXiD] = e.xi_d_dot;
  dx[kXiQ] = e.xi_q_dot;
  // Voltage sensors: phase to a resistor (virtual) neutral, i.e. Eq. 1's balanced-star voltage.
  const double um = (e.pole_u[0] + e.pole_u[1] + e.pole_u[2]) / 3.0;
  dx[kSensVa] = (e.pole_u[0] - um - x[kSensVa]) / tau_v_;
  dx[kSensVb] = (e.pole_u[1] - um - x[kSensVb]) / tau_v_;
  dx[kSensVc] = (e.pole_u[2] - um - x[kSensVc]) / tau_v_;
  for (int i = 0; i < kActuatorStates; ++i) {
    if (!std::isfinite(dx[i])) return 1;
  }
  return 0;
}

PowerFlows ActuatorModel::power_flows(const double* x, double rod_force_n) const {
  (void)rod_force_n;
  Electrical e;
  evaluate_electrical(x, e);
  PowerFlows f;
  const Vec3 i = phase_currents(x);
  f.electrical_input_w = e.pole_u.dot(i);  // neutral potential cancels since sum(i) = 0
  f.copper_w = e.copper_w;
  const double wm = x[kOmegaM], wsc = x[kOmegaS];
  const double d = x[kDefl] - bl_center_;
  const double dd = wm / gear_ratio_ - wsc;
  const double s = ramp(d - bl_half_, bl_eps_) - ramp(-d - bl_half_, bl_eps_);
  const double s_slope = ramp_slope(d - bl_half_, bl_eps_) + ramp_slope(-d - bl_half_, bl_eps_);
  const double t_rs = bl_k_ * s + bl_c_ * s_slope * dd;
  f.friction_w = (stribeck_friction(wm, fr_gb_s_, fr_gb_d_, fr_gb_x_, eps_gb_) + fr_gb_c_ * wm * std::abs(wm)) * wm +
                 (stribeck_friction(wsc, fr_rs_s_, fr_rs_d_, fr_rs_x_, eps_rs_) + fr_rs_c_ * wsc) * wsc;
  f.efficiency_w = (1.0 - eta_gb_) * std::abs(e.torque) * smooth_sign(wm, eps_gb_) * wm +
                   (1.0 - eta_rs_) * std::abs(t_rs) * smooth_sign(wsc, eps_rs_) * wsc;
  f.backlash_damping_w = bl_c_ * s_slope * dd * dd;
  const double w_mag = 0.5 * e.iw.dot(winding_l_ * e.iw);
  const double w_kin = 0.5 * j_motor_ * wm * wm + 0.5 * j_screw_ * wsc * wsc;
  const double w_spring = bl_k_ * (ramp_integral(d - bl_half_, bl_eps_) + ramp_integral(-d - bl_half_, bl_eps_));
  f.stored_j = w_mag + w_kin + w_spring;
  return f;
}

double ActuatorModel::quantize(double v, double range, int bits) const {
  const double lsb = 2.0 * range / std::ldexp(1.0, bits);
  return std::clamp(std::round(v / lsb) * lsb, -range, range);
}

void ActuatorModel::sample_outer_sensors(std::uint64_t step, double t, const double* x, double rod_force_n) {
  (void)t;
  const SensorParams& sp = spec_.nominal.sensors;
  // Resolver: absolute shaft angle with noise, 2^bits counts per revolution.
  const double counts = std::ldexp(1.0, sp.resolver_bits) / kTwoPi;
  const double theta_meas = std::round((motor_angle(x) + sp.resolver_noise_rad * noise_outer_.next()) * counts) /
                            counts;
  const double x_meas = quantize(rod_position_m(x) + sp.lvdt_offset_m + sp.lvdt_noise_m * noise_outer_.next(),
                                 sp.lvdt_range_m, sp.lvdt_bits);
  const double f_meas = quantize(rod_force_n + sp.force_noise_n * noise_outer_.next(), sp.force_range_n, sp.force_bits);
  if (first_sample_) {
    theta_meas_prev_ = theta_meas;
    speed_est_ = 0.0;
    pos_est_ = x_meas;
    force_est_ = f_meas;
    first_sample_ = false;
  } else {
    const double raw_speed = (theta_meas - theta_meas_prev_) / h_;
    theta_meas_prev_ = theta_meas;
    speed_est_ += speed_alpha_ * (raw_speed - speed_est_);
    pos_est_ += lvdt_alpha_ * (x_meas - pos_est_);
    force_est_ += force_alpha_ * (f_meas - force_est_);
  }
  sampled_step_ = step;
}

Exchange ActuatorModel::local_output(std::uint64_t step, const double* x) const {
  if (step != sampled_step_) throw std::logic_error("local_output: sensors not sampled for this step");
  return Exchange{step, force_est_, rod_position_m(x), rod_velocity_mps(x)};
}

void ActuatorModel::update_outer_loops(double t, const Exchange& partner) {
  double w_ref = 0.0;
  if (spec_.role == ActuatorRole::kOpposing) {
    // Force-control mode on the load cell (opposing role, §4).
    const double e = force_command_n(t) - force_est_;
    xi_force_ += ki_f_ * e * h_;
    w_ref = kp_f_ * e + xi_force_;
  } else {
    const TestProfileParams& tp = spec_.nominal.test;
    const double rate = t < tp.duration_s
                            ? tp.monitored_speed_fraction * spec_.nominal.motor.max_speed_rad_s / ratio_rad_per_m_
                            : 0.0;
    w_ref = ratio_rad_per_m_ * (rate + kp_x_ * (position_command_m(t) - pos_est_));
    if (spec_.role == ActuatorRole::kActiveActive) {
      // Force-fighting compensation (§2): PI on the force difference with the partner.
      const double df = 0.5 * (force_est_ - partner.force_sensor_n);
      xi_ff_ += k_ff_ * spec_.nominal.control.force_integral_ratio * kTwoPi * spec_.nominal.control.force_bandwidth_hz *
                df * h_;
      w_ref -= k_ff_ * df + xi_ff_;
    }
  }
  // Speed PI on the resolver-derived speed, conditional integration at the current limit.
  const double e = w_ref - speed_est_;
  const double unsat = kp_w_ * e + xi_speed_;
  const double sat = std::clamp(unsat, -i_max_, i_max_);
  if (sat == unsat || (unsat > i_max_ && e < 0) || (unsat < -i_max_ && e > 0)) xi_speed_ += ki_w_ * e * h_;
  iq_ref_ = sat;
  id_ref_ = 0.0;
}

Vec3 ActuatorModel::pwm_period_start(double t, const double* x) {
  (void)t;
  // Digital d-q current loop synchronous with the carrier valley (ripple-free sampling point),
  // one carrier period of computation delay, angle advanced by 1.5 periods to compensate.
  const SensorParams& sp = spec_.nominal.sensors;
  Vec3 meas;
  for (int j = 0; j < 3; ++j)
    meas[j] = quantize(x[kSensIa + j] + sp.current_noise_a * noise_adc_.next(), sp.current_range_a, sp.current_bits);
  const double th = electrical_angle(x);
  Vec3 sn, cs;
  three_phase(std::sin(th), std::cos(th), sn, cs);
  const double id = (2.0 / 3.0) * cs.dot(meas);
  const double iq = -(2.0 / 3.0) * sn.dot(meas);
  const double ed = id_ref_ - id, eq = iq_ref_ - iq;
  const double we = pole_pairs_ * speed_est_;
  const double vdu = kp_i_ * ed + xi_d_dig_ - we * ld_nom_ * iq_ref_;
  const double vqu = kp_i_ * eq + xi_q_dig_ + we * (flux_nom_ + ld_nom_ * id_ref_);
  const double mag = std::sqrt(vdu * vdu + vqu * vqu);
  const double scale = mag > v_max_ ? v_max_ / mag : 1.0;
  const double vd = vdu * scale, vq = vqu * scale;
  xi_d_dig_ += pwm_period_ * (ki_i_ * ed + (ki_i_ / kp_i_) * (vd - vdu));
  xi_q_dig_ += pwm_period_ * (ki_i_ * eq + (ki_i_ / kp_i_) * (vq - vqu));
  const double th_apply = th + 1.5 * we * pwm_period_;
  three_phase(std::sin(th_apply), std::cos(th_apply), sn, cs);
  const Vec3 applied = next_duty_;
  for (int j = 0; j < 3; ++j) {
    const double v = vd * cs[j] - vq * sn[j];
    next_duty_[j] = 0.5 * (std::clamp(v / (0.5 * vdc_), -1.0, 1.0) + 1.0);
  }
  return applied;
}

void ActuatorModel::acquire(double t, const double* x, double rod_force_n) {
  const SensorParams& sp = spec_.nominal.sensors;
  auto push = [&](std::vector<float>& v, double value) { v.push_back(static_cast<float>(value)); };
  push(window_.i_a,
       quantize(x[kSensIa] + sp.current_noise_a * noise_acq_i_.next(), sp.current_range_a, sp.current_bits));
  push(window_.i_b,
       quantize(x[kSensIb] + sp.current_noise_a * noise_acq_i_.next(), sp.current_range_a, sp.current_bits));
  push(window_.i_c,
       quantize(x[kSensIc] + sp.current_noise_a * noise_acq_i_.next(), sp.current_range_a, sp.current_bits));
  if (spec_.voltage_sensors) {
    push(window_.v_a,
         quantize(x[kSensVa] + sp.voltage_noise_v * noise_acq_v_.next(), sp.voltage_range_v, sp.voltage_bits));
    push(window_.v_b,
         quantize(x[kSensVb] + sp.voltage_noise_v * noise_acq_v_.next(), sp.voltage_range_v, sp.voltage_bits));
    push(window_.v_c,
         quantize(x[kSensVc] + sp.voltage_noise_v * noise_acq_v_.next(), sp.voltage_range_v, sp.voltage_bits));
  }
  // Theoretical currents (§7): inverse Park of the controller's d-q references on the measured angle.
  const double th = electrical_angle(x);
  Vec3 sn, cs;
  three_phase(std::sin(th), std::cos(th), sn, cs);
  push(window_.ihat_a, id_ref_ * cs[0] - iq_ref_ * sn[0]);
  push(window_.ihat_b, id_ref_ * cs[1] - iq_ref_ * sn[1]);
  push(window_.ihat_c, id_ref_ * cs[2] - iq_ref_ * sn[2]);
  temp_sum_ += winding_temp_c(x);
  force_sum_ += rod_force_n;
  speed_sum_ += x[kOmegaM];
  const double pe = rod_position_m(x) - position_command_m(t);
  pos_err_sq_ += pe * pe;
  ++n_acq_;
  if (spec_.record_true_waveforms) {
    waveforms_.i_a.push_back(x[kIa]);
    waveforms_.i_b.push_back(x[kIb]);
    waveforms_.i_c.push_back(-x[kIa] - x[kIb]);
    waveforms_.i_f.push_back(x[kIf]);
    waveforms_.winding_temp_c.push_back(winding_temp_c(x));
  }
}

void ActuatorModel::accumulate_truth(double dt, const double* xl, const double* xr) {
  const Vec3 il = phase_currents(xl), ir = phase_currents(xr);
  for (int j = 0; j < 3; ++j) i_sq_int_[j] += 0.5 * dt * (il[j] * il[j] + ir[j] * ir[j]);
  if_sq_int_ += 0.5 * dt * (xl[kIf] * xl[kIf] + xr[kIf] * xr[kIf]);
  truth_time_ += dt;
}

AcquisitionWindow ActuatorModel::take_window() {
  window_.winding_temp_c = n_acq_ > 0 ? temp_sum_ / static_cast<double>(n_acq_)
                                      : winding_temp_c(initial_state().data());
  return std::move(window_);
}

ActuatorTruth ActuatorModel::truth() const {
  ActuatorTruth t = waveforms_;
  const double tt = truth_time_ > 0 ? truth_time_ : 1.0;
  for (int j = 0; j < 3; ++j) t.phase_current_rms_a[j] = std::sqrt(i_sq_int_[j] / tt);
  t.fault_current_rms_a = std::sqrt(if_sq_int_ / tt);
  const double n = n_acq_ > 0 ? static_cast<double>(n_acq_) : 1.0;
  t.mean_winding_temp_c = temp_sum_ / n;
  t.mean_rod_force_n = force_sum_ / n;
  t.rms_position_error_m = std::sqrt(pos_err_sq_ / n);
  t.mean_motor_speed_rad_s = speed_sum_ / n;
  return t;
}

}  // namespace phm::plant
