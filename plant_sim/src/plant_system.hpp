// The ODE system shared by both execution modes: one or two ActuatorModels plus the surface
// (Eq. 13). With two actuators it is the monolithic pair; with one it is a co-simulation side
// whose surface is a local replica driven by the partner's exchanged rod position/velocity
// (first-order extrapolated over the macro step). Internal to plant_sim.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "exponential_partition.hpp"
#include "exponential_rk.hpp"
#include "phm/plant_sim/actuator_model.hpp"
#include "sundials_solvers.hpp"

namespace phm::plant::detail {

class PlantSystem {
 public:
  PlantSystem(std::vector<ActuatorModel*> actuators, bool energy_audit);

  // Sensors of every actuator at t_k (outer-loop sample, start of macro step k).
  void sample_sensors(std::uint64_t k);
  Exchange output(int i, std::uint64_t k) const;
  // Replica mode only: the partner's values at t_k, used over [t_k, t_k+1].
  void set_partner(const Exchange& partner);
  // Integrates macro step k, [t_k, t_k+1], with the controllers' references already updated.
  void advance(std::uint64_t k);

  double rod_force(int i) const;
  const double* actuator_state(int i) const { return y_.data() + kActuatorStates * i; }
  EnergyAudit energy() const { return energy_; }
  SolverStats stats() const;

 private:
  static int rhs(double t, const double* y, double* yd, void* self) noexcept;
  // Slow partition of kExponentialMri: f(t, y) - J y.
  static int rhs_slow(double t, const double* y, double* yd, void* self) noexcept;
  double attachment(int i, const double* y) const;
  // Writes the algebraic (quasi-steady) states of every actuator into y.
  void project(double* y) const;
  void power_sample(const double* y, double& p_in, double& p_loss_cu, double& p_fric, double& p_eff, double& p_damp,
                    double& p_load) const;
  double stored_energy(const double* y) const;
  void energy_segment(double dt, const double* yl, const double* yr);
  void advance_averaged(std::uint64_t k);
  // kExponentialMri: integrates macro step k into outs_ (false: outside the linear regime; the
  // caller then uses the reference ERK). all: every acquisition point, else t_k+1 only.
  bool advance_exponential(bool all);
  // kExponentialRk: the same contract with the fixed-step exponential RK.
  bool advance_exponential_rk(bool all);
  // One pass of n_steps fixed steps over the macro step into outs_ (false on a failure, or with
  // check_regime when an actuator leaves its regime key).
  bool exponential_rk_pass(bool all, int n_steps, bool check_regime, const std::array<int, 2>& key);
  // Defines and activates actuator i's blocks of J for regime key (>= 0).
  void activate_regime(int i, int key);
  // J of actuator i's fast couplings (rows and columns idx) at the state y, by central
  // differences of ActuatorModel::derivatives (exact for the linear couplings up to rounding).
  Eigen::MatrixXd fast_jacobian(int i, const double* y, const std::vector<int>& idx) const;
  void advance_switching(std::uint64_t k);
  // kArkImex: makes the stiff linear couplings J of the current
  // regime active in fast_ (cached per regime; outside a linear regime, J at the current state).
  void activate_fast_jacobian();
  static int rhs_fast(double t, const double* y, double* yd, void* self) noexcept;
  static void jac_fast(double* a, void* self) noexcept;

  std::vector<ActuatorModel*> acts_;
  int n_act_;
  int n_;
  SurfaceParams surface_;
  InverterLevel level_;
  SolverOptions solver_opts_;
  double h_;
  std::uint64_t load_step_index_;
  double load_force_;
  double aero_ = 0.0;
  bool first_ = true;
  bool energy_audit_;
  Exchange partner_{};
  double t_k_ = 0.0;
  int acq_per_step_, pwm_per_step_, pwm_per_acq_;
  std::uint64_t acq_first_, acq_end_;
  double f_acq_, t_pwm_;
  std::vector<double> y_;
  std::unique_ptr<CvodeSolver> cvode_;
  std::unique_ptr<ErkSolver> erk_;
  std::unique_ptr<ExponentialPartition> fast_;
  std::unique_ptr<MriSolver> mri_;
  std::unique_ptr<ArkImexSolver> imex_;
  std::unique_ptr<ExponentialRk> exprk_;
  long jac_version_ = -1;
  int mri_substeps_ = 1;
  long fallbacks_ = 0;
  long local_macro_steps_ = 0;   // kExponentialRk: macro steps in local mode
  std::vector<double> outs_;     // (acq_per_step_ + 1) x n_: states at the macro step's output points
  std::vector<double> out_t_;    // their times
  std::vector<double> stage_y_;  // kExponentialRk: the state within a macro step
  long restarts_ = 0;
  EnergyAudit energy_;
  double stored_initial_ = 0.0;
};

}  // namespace phm::plant::detail
