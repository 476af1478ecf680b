// One electro-mechanical actuator of the pair (paper §3): EPU (Eq. 1, averaged or switching),
// PMSM in abc quantities with position-dependent flux (Eq. 2-3), turn-to-turn short (Eq. 5 or
// the inter-turn loop model), winding thermal model (Eq. 4), gearbox with friction (Eq. 8-9),
// elasto-backlash (Eq. 10), roller screw (Eq. 11-12), sensors and the three nested control loops
// with force-fighting compensation (§2). The surface (Eq. 13) is outside: the actuator only sees
// the force F_s that its rod attachment transmits.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "phm/plant_sim/normal_variate.hpp"
#include "phm/plant_sim/test_plan.hpp"
#include "phm/plant_sim/types.hpp"

namespace phm::plant {

// Continuous state of one actuator.
enum ActuatorStateIndex : Eigen::Index {
  kIa,         // phase a current (A); i_c = -i_a - i_b (isolated neutral)
  kIb,         // phase b current (A)
  kIf,         // shorted-turn loop current through R_f (A), inter-turn model only
  kDefl,       // backlash deflection theta_m / tau - theta_s (rad), Eq. 10 argument
  kOmegaM,     // motor speed (rad/s)
  kThetaS,     // screw angle (rad); rod position x = theta_s p / 2 pi
  kOmegaS,     // screw speed (rad/s)
  kDeltaTemp,  // winding temperature above ambient, theta_th of Eq. 4 (K)
  kSensIa,     // current-sensor analog filter outputs (A)
  kSensIb,
  kSensIc,
  kXiD,  // d/q current PI integrators (V), averaged level only
  kXiQ,
  kSensVa,  // phase-voltage sensor filter outputs (V)
  kSensVb,
  kSensVc,
  kActuatorStates
};
using ActuatorState = Eigen::Matrix<double, kActuatorStates, 1>;
using Vec3 = Eigen::Vector3d;

// Instantaneous power flows of one actuator (W), for the energy audit.
struct PowerFlows {
  double electrical_input_w = 0.0;
  double copper_w = 0.0;
  double friction_w = 0.0;
  double efficiency_w = 0.0;
  double backlash_damping_w = 0.0;
  double stored_j = 0.0;  // magnetic + kinetic + backlash spring energy (J)
};

class ActuatorModel {
 public:
  explicit ActuatorModel(const ActuatorTestSpec& spec);

  ActuatorState initial_state() const;

  // dx/dt given the rod force F_s (N, positive when the rod pushes the surface). noexcept:
  // returns 0, or >0 for a recoverable failure (non-finite values).
  int derivatives(const double* x, double rod_force_n, double* dx) const noexcept;

  // Outer loops (speed, position, force, force-fighting) at the macro step: sample the sensors
  // at t_k, then update the held current references using the partner's exchanged values.
  void sample_outer_sensors(std::uint64_t step, double t, const double* x, double rod_force_n);
  Exchange local_output(std::uint64_t step, const double* x) const;
  void update_outer_loops(double t, const Exchange& partner);

  // Switching level: called at each carrier valley; runs the digital current loop and returns
  // the duty cycles to apply over this carrier period (computed one period earlier).
  Vec3 pwm_period_start(double t, const double* x);
  void set_pole_states(const std::array<double, 3>& q) { pole_q_ = q; }
  void set_pole(int phase, double q) { pole_q_[static_cast<std::size_t>(phase)] = q; }

  // Acquisition chain sample at t (inside the window) and noise-free truth.
  void acquire(double t, const double* x, double rod_force_n);
  void accumulate_truth(double dt, const double* x_left, const double* x_right);

  PowerFlows power_flows(const double* x, double rod_force_n) const;

  double rod_position_m(const double* x) const { return x[kThetaS] * lead_over_2pi_; }
  double rod_velocity_mps(const double* x) const { return x[kOmegaS] * lead_over_2pi_; }
  double motor_angle(const double* x) const { return gear_ratio_ * (x[kDefl] + x[kThetaS]); }
  double electrical_angle(const double* x) const { return pole_pairs_ * motor_angle(x); }
  Vec3 phase_currents(const double* x) const { return {x[kIa], x[kIb], -x[kIa] - x[kIb]}; }
  double motor_torque_nm(const double* x) const;
  double winding_temp_c(const double* x) const { return ambient_c_ + x[kDeltaTemp]; }
  double iq_reference() const { return iq_ref_; }
  double position_command_m(double t) const;
  double force_command_n(double t) const;

  const ActuatorTestSpec& spec() const { return spec_; }
  AcquisitionWindow take_window();
  ActuatorTruth truth() const;
  // Time constant of the shorted-turn loop, (mu^2 L_m + mu L_ls) / (mu R + R_f); +inf without one.
  double fault_loop_time_constant_s() const;
  // True when the shorted-turn loop current is algebraic (quasi-steady reduction, see
  // SolverOptions): x[kIf] is then not integrated (dx[kIf] = 0) and the model uses the
  // algebraic value; project_algebraic_states writes it into x[kIf] (for truth and outputs).
  bool fault_loop_quasi_steady() const { return qss_fault_; }
  void project_algebraic_states(double* x) const noexcept;
  // Regime of the exponential fast partition (kExponentialMri): a small key (backlash contact
  // side, screw power-flow direction) while the fast couplings are linear, -1 outside (current
  // PI saturated, backlash in a contact corner, a speed near zero, switching level).
  int fast_linear_regime(const double* x) const noexcept;
  // The averaged current PI at its voltage-vector or duty limit (one of fast_linear_regime's -1).
  bool current_loop_saturated(const double* x) const noexcept;
  // The regime key whose J is nearest where fast_linear_regime says -1 for a bounded nonlinearity
  // (a backlash contact corner: the nearer side; a speed near zero or a reversing screw torque:
  // the contact side with backward flow); fast_linear_regime(x) where that is >= 0.
  int nearest_linear_regime(const double* x) const noexcept;
  // Per-state absolute tolerances for the integrators.
  ActuatorState absolute_tolerances() const;

 private:
  struct Electrical;  // evaluated electrical quantities shared by derivatives and power_flows
  void evaluate_electrical(const double* x, Electrical& e) const noexcept;
  Vec3 pole_duty_averaged(const double* x, const Vec3& sn, const Vec3& cs, double& vd_unsat, double& vq_unsat,
                          double& vd, double& vq, double& ed, double& eq) const noexcept;
  double quantize(double v, double range, int bits) const;

  ActuatorTestSpec spec_;
  // Electrical network (windings a, b, c and the shorted part of the faulted phase).
  bool inter_turn_ = false;
  int faulted_phase_ = 0;
  Eigen::Matrix4d winding_l_ = Eigen::Matrix4d::Zero();
  Eigen::Vector4d winding_r20_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d flux_share_ = Eigen::Vector4d::Zero();
  std::array<int, 4> winding_phase_{0, 1, 2, 0};
  Eigen::Matrix<double, 4, 3> winding_map_ = Eigen::Matrix<double, 4, 3>::Zero();  // I_w = C x_i
  Eigen::Matrix<double, 3, 4> constraint_ = Eigen::Matrix<double, 3, 4>::Zero();   // A
  Eigen::Matrix3d network_inv_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d network_ = Eigen::Matrix3d::Identity();
  bool qss_fault_ = false;
  double fault_r_ = 0.0;
  // Constants derived from the parameters.
  int pole_pairs_ = 4;
  double flux_ = 0.0, h5_ = 0.0, alpha_cu_ = 0.0, t_ref_ = 20.0;
  double ambient_c_ = 20.0;
  double vdc_ = 270.0, eta_epu_ = 1.0;
  double lead_over_2pi_ = 0.0, gear_ratio_ = 4.0;
  double j_motor_ = 0.0, j_screw_ = 0.0;
  double eta_gb_ = 1.0, eta_rs_ = 1.0;
  double fr_gb_s_ = 0, fr_gb_d_ = 0, fr_gb_x_ = 1, fr_gb_c_ = 0, eps_gb_ = 1;
  double fr_rs_s_ = 0, fr_rs_d_ = 0, fr_rs_x_ = 1, fr_rs_c_ = 0, eps_rs_ = 1;
  double bl_center_ = 0, bl_half_ = 0, bl_k_ = 0, bl_c_ = 0, bl_eps_ = 0;
  double h_th_ = 1, c_th_ = 1;
  double tau_i_ = 1, tau_v_ = 1;
  // Controller design (nominal parameters).
  double ld_nom_ = 0, flux_nom_ = 0, kt_nom_ = 0;
  double kp_i_ = 0, ki_i_ = 0, v_max_ = 0;
  double kp_w_ = 0, ki_w_ = 0, i_max_ = 0;
  double kp_x_ = 0, kp_f_ = 0, ki_f_ = 0, k_ff_ = 0;
  double ratio_rad_per_m_ = 0, h_ = 5e-4, pwm_period_ = 5e-5;
  double speed_alpha_ = 1, lvdt_alpha_ = 1, force_alpha_ = 1;
  // Held references and discrete controller state.
  double iq_ref_ = 0.0, id_ref_ = 0.0;
  double xi_speed_ = 0.0, xi_force_ = 0.0, xi_ff_ = 0.0;
  double theta_meas_prev_ = 0.0, speed_est_ = 0.0, pos_est_ = 0.0, force_est_ = 0.0;
  bool first_sample_ = true;
  std::uint64_t sampled_step_ = 0;
  double xi_d_dig_ = 0.0, xi_q_dig_ = 0.0;
  Vec3 next_duty_{0.5, 0.5, 0.5};
  std::array<double, 3> pole_q_{0.5, 0.5, 0.5};
  // Sensor noise: outer-loop sensors, control ADC, acquired currents, acquired voltages.
  // Independent, portable Gaussian streams (normal_variate.hpp), one per sensor group, so that
  // enabling one sensor group does not shift the others' noise.
  NormalVariate noise_outer_, noise_adc_, noise_acq_i_, noise_acq_v_;
  // Acquisition and truth accumulators.
  AcquisitionWindow window_;
  double temp_sum_ = 0.0, force_sum_ = 0.0, pos_err_sq_ = 0.0, speed_sum_ = 0.0;
  long n_acq_ = 0;
  std::array<double, 3> i_sq_int_{0, 0, 0};
  double if_sq_int_ = 0.0, truth_time_ = 0.0;
  ActuatorTruth waveforms_;  // record_true_waveforms: the sampled noise-free states
};

// Eq. 13: the surface equivalent mass driven by the attachments' forces and the load F_A.
inline double surface_acceleration(const SurfaceParams& s, double total_attachment_force_n, double aero_load_n) {
  return (total_attachment_force_n - aero_load_n) / s.mass_kg;
}
// Force of one attachment, k_s (x - y) + c_s (x' - y') (Eq. 13), = that actuator's load cell.
inline double attachment_force(const SurfaceParams& s, double x, double v, double y, double vy) {
  return s.stiffness_n_per_m * (x - y) + s.damping_ns_per_m * (v - vy);
}

}  // namespace phm::plant
