// Problem solved: integrate the pair (or one co-simulation side) over one outer-loop macro step.
//
// State: [actuator 0 (kActuatorStates), (actuator 1), y, y'] with Eq. 13
//   m_s y'' = sum_i [k_s (x_i - y) + c_s (x_i' - y')] - F_A,
// where in replica mode the partner's x_2(t) = x_2(t_k) + x_2'(t_k) (t - t_k), x_2' = x_2'(t_k).
//
// How the discontinuities are handled:
//  - controller samples (outer loops, 2 kHz): integrator stop at every t_k; the held current
//    references change there; ERK and MRIStep restart (one-step methods), CVODE continues
//    (optionally restarts, SolverOptions);
//  - averaged level, kExponentialMri (experimental, see types.hpp): f = (f - J y) + J y with J the stiff linear
//    couplings of each actuator (a fixed Jacobian per regime, by central differences of the RHS),
//    J y integrated exactly by ExponentialPartition inside ARKODE MRIStep; macro steps outside
//    the linear regime are redone with the reference ERK;
//  - averaged level, kArkImex (measured alternative): the same J y implicit in ARKODE ARKStep
//    (linear implicit part, dense direct solver, J supplied), f - J y explicit, restarted at t_k;
//  - the §4.1 step load: on the macro grid, CVODE is restarted at that instant;
//  - PWM edges (switching level): each carrier period is split at its 2 x 3 x n_act edges
//    (regular-sampled triangular carrier: edges at t0 + d T/2 and t0 + T - d T/2) and every smooth
//    piece is integrated by a restarted explicit RK (Bogacki-Shampine 3(2)) from edge to edge;
//  - friction sign and the backlash dead zone are smooth (actuator_model.cpp), so no root finding.

#include "plant_system.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace phm::plant::detail {

PlantSystem::PlantSystem(std::vector<ActuatorModel*> actuators, bool energy_audit)
    : acts_(std::move(actuators)), energy_audit_(energy_audit) {
  if (acts_.empty() || acts_.size() > 2) throw std::invalid_argument("PlantSystem takes one or two actuators");
  n_act_ = static_cast<int>(acts_.size());
  n_ = n_act_ * kActuatorStates + 2;
  const ActuatorTestSpec& s = acts_[0]->spec();
  const PlantParams& p = s.nominal;
  surface_ = p.surface;
  level_ = s.inverter;
  solver_opts_ = s.solver;
  h_ = 1.0 / p.control.outer_loop_rate_hz;
  load_step_index_ = static_cast<std::uint64_t>(std::llround(s.load.time_s / h_));
  load_force_ = s.load.force_n;
  f_acq_ = p.sensors.acquisition_rate_hz;
  t_pwm_ = 1.0 / p.epu.pwm_frequency_hz;
  acq_per_step_ = static_cast<int>(std::llround(f_acq_ * h_));
  pwm_per_step_ = static_cast<int>(std::llround(p.epu.pwm_frequency_hz * h_));
  pwm_per_acq_ = pwm_per_step_ / acq_per_step_;
  acq_first_ = static_cast<std::uint64_t>(std::llround(p.test.acquisition_start_s * f_acq_));
  acq_end_ = static_cast<std::uint64_t>(std::llround(p.test.duration_s * f_acq_));
  if (energy_audit_ && (level_ != InverterLevel::kAveraged || n_act_ != 2))
    throw std::invalid_argument("energy audit: monolithic averaged level only");

  y_.assign(static_cast<std::size_t>(n_), 0.0);
  std::vector<double> atol(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_act_; ++i) {
    const ActuatorState x0 = acts_[i]->initial_state();
    const ActuatorState a = acts_[i]->absolute_tolerances();
    for (int j = 0; j < kActuatorStates; ++j) {
      y_[static_cast<std::size_t>(i * kActuatorStates + j)] = x0[j];
      atol[static_cast<std::size_t>(i * kActuatorStates + j)] = a[j];
    }
  }
  y_[static_cast<std::size_t>(n_ - 2)] = p.test.initial_rod_position_m;  // springs unloaded at rest
  y_[static_cast<std::size_t>(n_ - 1)] = 0.0;
  atol[static_cast<std::size_t>(n_ - 2)] = 1e-10 * solver_opts_.atol_scale;
  atol[static_cast<std::size_t>(n_ - 1)] = 1e-8 * solver_opts_.atol_scale;
  bool use_cvode = solver_opts_.averaged == AveragedIntegrator::kCvodeBdf;
  if (solver_opts_.averaged == AveragedIntegrator::kAuto)
    for (const ActuatorModel* a : acts_)
      use_cvode = use_cvode || (!a->fault_loop_quasi_steady() && a->fault_loop_time_constant_s() < 2.5e-6);
  if (level_ == InverterLevel::kAveraged && use_cvode)
    cvode_ = std::make_unique<CvodeSolver>(n_, &PlantSystem::rhs, this, 0.0, y_.data(), solver_opts_.rtol, atol);
  else
    erk_ = std::make_unique<ErkSolver>(n_, &PlantSystem::rhs, this, 0.0, y_.data(), solver_opts_.rtol, atol);
  if (level_ == InverterLevel::kAveraged && !cvode_ && solver_opts_.averaged == AveragedIntegrator::kArkImex) {
    if (solver_opts_.imex_order < 3 || solver_opts_.imex_order > 5)
      throw std::invalid_argument("imex_order must be 3, 4 or 5");
    erk_.reset();
    fast_ = std::make_unique<ExponentialPartition>(n_);
    imex_ = std::make_unique<ArkImexSolver>(n_, &PlantSystem::rhs_slow, &PlantSystem::rhs_fast, &PlantSystem::jac_fast,
                                            this, 0.0, y_.data(), solver_opts_.rtol, atol, solver_opts_.imex_order);
  }
  const bool exponential = solver_opts_.averaged == AveragedIntegrator::kExponentialMri;
  if (level_ == InverterLevel::kAveraged && exponential && !cvode_) {
    if (solver_opts_.mri_slow_steps_per_macro_step < 1)
      throw std::invalid_argument("mri_slow_steps_per_macro_step must be at least 1");
    mri_substeps_ = solver_opts_.mri_slow_steps_per_macro_step;
    fast_ = std::make_unique<ExponentialPartition>(n_);
    mri_ = std::make_unique<MriSolver>(n_, &PlantSystem::rhs_slow, this, fast_.get(), 0.0, y_.data());
  }
  if (level_ == InverterLevel::kAveraged && solver_opts_.averaged == AveragedIntegrator::kExponentialRk && !cvode_) {
    if (solver_opts_.exp_rk_steps_per_macro_step < 1 || solver_opts_.exp_rk_window_steps_per_macro_step < 1)
      throw std::invalid_argument("exp_rk steps per macro step must be at least 1");
    fast_ = std::make_unique<ExponentialPartition>(n_);
    exprk_ = std::make_unique<ExponentialRk>(n_, solver_opts_.exp_rk_order, &PlantSystem::rhs_slow, this, fast_.get());
  }
  outs_.assign(static_cast<std::size_t>((acq_per_step_ + 1) * n_), 0.0);
  out_t_.assign(static_cast<std::size_t>(acq_per_step_ + 1), 0.0);
  if (energy_audit_) stored_initial_ = stored_energy(y_.data());
}

double PlantSystem::attachment(int i, const double* y) const {
  const double* x = y + kActuatorStates * i;
  return attachment_force(surface_, acts_[i]->rod_position_m(x), acts_[i]->rod_velocity_mps(x), y[n_ - 2], y[n_ - 1]);
}

void PlantSystem::project(double* y) const {
  for (int i = 0; i < n_act_; ++i) acts_[i]->project_algebraic_states(y + kActuatorStates * i);
}

double PlantSystem::rod_force(int i) const { return attachment(i, y_.data()); }

int PlantSystem::rhs(double t, const double* y, double* yd, void* self) noexcept {
  auto* s = static_cast<PlantSystem*>(self);
  double total = 0.0;
  for (int i = 0; i < s->n_act_; ++i) {
    const double f = s->attachment(i, y);
    total += f;
    const int rc = s->acts_[i]->derivatives(y + kActuatorStates * i, f, yd + kActuatorStates * i);
    if (rc != 0) return rc;
  }
  if (s->n_act_ == 1) {
    const double xp = s->partner_.rod_position_m + s->partner_.rod_velocity_mps * (t - s->t_k_);
    total += attachment_force(s->surface_, xp, s->partner_.rod_velocity_mps, y[s->n_ - 2], y[s->n_ - 1]);
  }
  yd[s->n_ - 2] = y[s->n_ - 1];
  yd[s->n_ - 1] = surface_acceleration(s->surface_, total, s->aero_);  // Eq. 13
  return std::isfinite(yd[s->n_ - 1]) ? 0 : 1;
}

int PlantSystem::rhs_slow(double t, const double* y, double* yd, void* self) noexcept {
  auto* s = static_cast<PlantSystem*>(self);
  const int rc = rhs(t, y, yd, self);
  if (rc != 0) return rc;
  s->fast_->subtract(y, yd);
  return 0;
}

int PlantSystem::rhs_fast(double t, const double* y, double* yd, void* self) noexcept {
  (void)t;
  static_cast<PlantSystem*>(self)->fast_->apply(y, yd);
  return 0;
}

void PlantSystem::jac_fast(double* a, void* self) noexcept { static_cast<PlantSystem*>(self)->fast_->fill_dense(a); }

namespace {
// The fast couplings of one actuator (state indices within the actuator): the electrical
// network with the current-sensor filters, the current PI's proportional path and the
// voltage-sensor filters; and the elasto-backlash between motor and screw.
const std::vector<int> kElectricalBlock = {kIa, kIb, kIf, kSensIa, kSensIb, kSensIc, kSensVa, kSensVb, kSensVc};
const std::vector<int> kMechanicalBlock = {kDefl, kOmegaM, kOmegaS};
double fd_step(int state) {
  switch (state) {
    case kDefl: return 1e-7;
    case kOmegaM:
    case kOmegaS: return 1e-3;
    case kSensVa:
    case kSensVb:
    case kSensVc: return 1e-2;
    default: return 1e-3;
  }
}
}  // namespace

Eigen::MatrixXd PlantSystem::fast_jacobian(int i, const double* y, const std::vector<int>& idx) const {
  const double* x0 = y + kActuatorStates * i;
  const double f = attachment(i, y);  // the rod force is held: surface coupling stays slow
  const auto m = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd j(m, m);
  ActuatorState xp, xm, dp, dm;
  for (Eigen::Index c = 0; c < m; ++c) {
    const int col = idx[static_cast<std::size_t>(c)];
    const double d = fd_step(col);
    for (int q = 0; q < kActuatorStates; ++q) xp[q] = xm[q] = x0[q];
    xp[col] += d;
    xm[col] -= d;
    if (acts_[i]->derivatives(xp.data(), f, dp.data()) != 0 || acts_[i]->derivatives(xm.data(), f, dm.data()) != 0)
      throw std::runtime_error("fast_jacobian: non-finite derivatives");
    for (Eigen::Index r = 0; r < m; ++r) {
      const int row = idx[static_cast<std::size_t>(r)];
      j(r, c) = (dp[row] - dm[row]) / (2.0 * d);
    }
  }
  return j;
}

void PlantSystem::sample_sensors(std::uint64_t k) {
  const double t = static_cast<double>(k) * h_;
  for (int i = 0; i < n_act_; ++i) acts_[i]->sample_outer_sensors(k, t, actuator_state(i), rod_force(i));
}

Exchange PlantSystem::output(int i, std::uint64_t k) const { return acts_[i]->local_output(k, actuator_state(i)); }

void PlantSystem::set_partner(const Exchange& partner) {
  if (n_act_ != 1) throw std::logic_error("set_partner: only a co-simulation side has a partner");
  partner_ = partner;
}

void PlantSystem::advance(std::uint64_t k) {
  t_k_ = static_cast<double>(k) * h_;
  if (n_act_ == 1 && partner_.step != k) throw std::logic_error("advance: partner exchange is not for this step");
  if (level_ == InverterLevel::kAveraged)
    advance_averaged(k);
  else
    advance_switching(k);
}

void PlantSystem::advance_averaged(std::uint64_t k) {
  const double t0 = t_k_, t1 = t_k_ + h_;
  const double fa = k >= load_step_index_ ? load_force_ : 0.0;
  const bool restart = first_ || fa != aero_ || solver_opts_.reinit_each_macro_step;
  aero_ = fa;
  if (cvode_ && restart && !first_) {
    cvode_->reinit(t0, y_.data());
    ++restarts_;
  }
  first_ = false;
  // Output points: the acquisition grid inside the window (acquisition, truth), every point with
  // the energy audit, else t_k+1 only (the integrators' steps do not depend on the outputs).
  const auto n_out = static_cast<std::uint64_t>(acq_per_step_);
  const std::uint64_t s0 = k * n_out;
  // (k = 0 keeps its outputs: ERK's first-step estimate looks at the first output time.)
  const bool all = energy_audit_ || k == 0 || (s0 + n_out >= acq_first_ && s0 <= acq_end_);
  for (int j = 0; j <= acq_per_step_; ++j)
    out_t_[static_cast<std::size_t>(j)] =
        j == 0 ? t0 : (j == acq_per_step_ ? t1 : static_cast<double>(s0 + static_cast<std::uint64_t>(j)) / f_acq_);
  std::copy(y_.begin(), y_.end(), outs_.begin());
  auto out = [&](int j) { return outs_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(n_); };

  bool done = false;
  if (imex_) {
    activate_fast_jacobian();
    const bool changed = fast_->version() != jac_version_;
    jac_version_ = fast_->version();
    imex_->reset(t0, y_.data(), t1, changed);
    ++restarts_;
    for (int j = 1; j <= acq_per_step_; ++j) {
      if (!all && j < acq_per_step_) continue;
      imex_->advance(out_t_[static_cast<std::size_t>(j)], out(j));
      project(out(j));
    }
    done = true;
  }
  if (!done && mri_) {
    done = advance_exponential(all);
    if (!done) ++fallbacks_;
  }
  if (!done && exprk_) {
    done = advance_exponential_rk(all);
    if (!done) ++fallbacks_;
  }
  if (!done) {
    if (erk_) {
      // Experiment (SolverOptions::erk_fixed_steps_per_macro_step): fixed steps before the window.
      const int nf = solver_opts_.erk_fixed_steps_per_macro_step;
      erk_->set_fixed_step(nf > 0 && !all && t0 >= solver_opts_.erk_fixed_from_s ? h_ / nf : 0.0);
      // One-step method: restarting at every controller sample is exact and cheap.
      erk_->reset(t0, y_.data(), t1);
      ++restarts_;
    }
    for (int j = 1; j <= acq_per_step_; ++j) {
      if (!all && j < acq_per_step_) continue;
      const double ts = out_t_[static_cast<std::size_t>(j)];
      if (cvode_)
        cvode_->advance(ts, t1, out(j));
      else
        erk_->advance(ts, out(j));
      project(out(j));
    }
  }
  std::copy(out(acq_per_step_), out(acq_per_step_) + n_, y_.begin());
  if (all) {
    for (int j = 0; j <= acq_per_step_; ++j) {
      const std::uint64_t s = s0 + static_cast<std::uint64_t>(j);
      if (j > 0) {
        const double dt = out_t_[static_cast<std::size_t>(j)] - out_t_[static_cast<std::size_t>(j - 1)];
        if (s - 1 >= acq_first_ && s <= acq_end_) {
          for (int i = 0; i < n_act_; ++i)
            acts_[i]->accumulate_truth(dt, out(j - 1) + kActuatorStates * i, out(j) + kActuatorStates * i);
        }
        if (energy_audit_) energy_segment(dt, out(j - 1), out(j));
      }
      if (j < acq_per_step_ && s >= acq_first_ && s < acq_end_) {
        for (int i = 0; i < n_act_; ++i)
          acts_[i]->acquire(out_t_[static_cast<std::size_t>(j)], out(j) + kActuatorStates * i, attachment(i, out(j)));
      }
    }
  }
  if (energy_audit_) energy_.stored_change_j = stored_energy(y_.data()) - stored_initial_;
}

void PlantSystem::activate_fast_jacobian() {
  for (int i = 0; i < n_act_; ++i) {
    auto offset = [&](const std::vector<int>& b) {
      std::vector<int> g(b);
      for (int& q : g) q += kActuatorStates * i;
      return g;
    };
    // Electrical block: linear with constant coefficients over a test (built once, as for
    // kExponentialMri); the mechanical block per regime, or at the current state outside one
    // (the split f = (f - J y) + J y is exact for any J: only the stability of the explicit part
    // depends on it).
    if (solver_opts_.imex_actuator_jacobian) {  // the whole actuator's Jacobian, at every macro step
      std::vector<int> all(kActuatorStates);
      for (int q = 0; q < kActuatorStates; ++q) all[static_cast<std::size_t>(q)] = q;
      fast_->define(2 * i, 0, offset(all), fast_jacobian(i, y_.data(), all));
      fast_->activate(2 * i, 0);
      continue;
    }
    if (!fast_->has(2 * i, 0))
      fast_->define(2 * i, 0, offset(kElectricalBlock), fast_jacobian(i, y_.data(), kElectricalBlock));
    fast_->activate(2 * i, 0);
    const int mk = acts_[i]->fast_linear_regime(y_.data() + kActuatorStates * i);
    if (mk < 0 || !fast_->has(2 * i + 1, mk))
      fast_->define(2 * i + 1, mk, offset(kMechanicalBlock), fast_jacobian(i, y_.data(), kMechanicalBlock));
    fast_->activate(2 * i + 1, mk);
  }
}

void PlantSystem::activate_regime(int i, int key) {
  auto offset = [&](const std::vector<int>& b) {
    std::vector<int> g(b);
    for (int& q : g) q += kActuatorStates * i;
    return g;
  };
  // The electrical block is linear with constant coefficients over a test (R at the winding
  // temperature of its first regime; the drift stays in the slow partition): built once. Without
  // an integrated shorted-turn loop (healthy, or its quasi-steady reduction) the i_f row and column
  // of J are zero: the block is then 8 x 8 and i_f a free row (its derivative is 0).
  if (!fast_->has(2 * i, 0)) {
    const Eigen::MatrixXd j = fast_jacobian(i, y_.data(), kElectricalBlock);
    const auto f = static_cast<Eigen::Index>(std::find(kElectricalBlock.begin(), kElectricalBlock.end(), kIf) -
                                             kElectricalBlock.begin());
    if (j.row(f).isZero(0.0) && j.col(f).isZero(0.0)) {
      std::vector<int> idx;
      std::vector<Eigen::Index> keep;
      for (std::size_t q = 0; q < kElectricalBlock.size(); ++q)
        if (kElectricalBlock[q] != kIf) {
          idx.push_back(kElectricalBlock[q]);
          keep.push_back(static_cast<Eigen::Index>(q));
        }
      fast_->define(2 * i, 0, offset(idx), j(keep, keep));
    } else {
      fast_->define(2 * i, 0, offset(kElectricalBlock), j);
    }
  }
  fast_->activate(2 * i, 0);
  if (key < 0 || !fast_->has(2 * i + 1, key))  // key -1: the J at y_ itself, redefined at every call
    fast_->define(2 * i + 1, key, offset(kMechanicalBlock), fast_jacobian(i, y_.data(), kMechanicalBlock));
  fast_->activate(2 * i + 1, key);
}

bool PlantSystem::exponential_rk_pass(bool all, int n_steps, bool check_regime, const std::array<int, 2>& key) {
  const double hs = h_ / static_cast<double>(n_steps);
  std::vector<double>& y = stage_y_;
  y = y_;
  int j = 1;  // next output point
  for (int s = 0; s < n_steps; ++s) {
    const double ta = t_k_ + static_cast<double>(s) * hs;
    if (exprk_->step(ta, hs, y.data()) != 0) return false;
    const bool last = s + 1 == n_steps;
    // Output points in (ta, ta + hs]: the continuous extension, or the step's end.
    for (; j <= acq_per_step_; ++j) {
      const double tj = out_t_[static_cast<std::size_t>(j)];
      const double theta = (tj - ta) / hs;
      const bool at_end = (j == acq_per_step_ && last) || std::abs(theta - 1.0) < 1e-9;
      if (!at_end && theta > 1.0) break;
      if (!all && j < acq_per_step_) continue;
      double* o = outs_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(n_);
      if (at_end)
        std::copy(y.begin(), y.end(), o);
      else if (exprk_->dense(theta, o) != 0)
        return false;
      project(o);
    }
    if (check_regime)
      for (int i = 0; i < n_act_; ++i)
        if (acts_[i]->fast_linear_regime(y.data() + kActuatorStates * i) != key[static_cast<std::size_t>(i)])
          return false;
  }
  return true;
}

bool PlantSystem::advance_exponential_rk(bool all) {
  // Regime mode: n fixed steps with each actuator's J of its linear regime at the macro step's
  // start (cached per regime), valid while every actuator stays in that regime.
  // Local mode, for a macro step that starts outside a linear regime (a backlash contact corner, a
  // speed within 20 sign-regularisation widths of zero, a reversing screw torque) or leaves its
  // regime: for each such actuator the mechanical J of its nearest regime if that one was defined
  // from a state inside it, else the J at the macro step's start state (not cached), held over the
  // macro step, and steps of at most h / exp_rk_local_steps_per_macro_step, so
  // that what that J does not capture stays inside the explicit method's stability region.
  // With the current PI saturated the reference ERK integrates the macro step (returns false).
  std::array<int, 2> key{};
  bool regime = true;
  for (int i = 0; i < n_act_; ++i) {
    const double* x = y_.data() + kActuatorStates * i;
    key[static_cast<std::size_t>(i)] = acts_[i]->fast_linear_regime(x);
    if (key[static_cast<std::size_t>(i)] < 0) {
      if (acts_[i]->current_loop_saturated(x)) return false;
      regime = false;
    }
  }
  const int n_base = all ? solver_opts_.exp_rk_window_steps_per_macro_step
                         : (t_k_ < solver_opts_.exp_rk_early_until_s ? solver_opts_.exp_rk_early_steps_per_macro_step
                                                                     : solver_opts_.exp_rk_steps_per_macro_step);
  if (regime) {
    for (int i = 0; i < n_act_; ++i) activate_regime(i, key[static_cast<std::size_t>(i)]);
    if (exponential_rk_pass(all, n_base, true, key)) return true;
  }
  if (solver_opts_.exp_rk_local_steps_per_macro_step <= 0) return false;
  ++local_macro_steps_;
  for (int i = 0; i < n_act_; ++i) {
    if (regime || key[static_cast<std::size_t>(i)] < 0) {
      // The nearest regime's J where one was already defined from a state inside it (a corner,
      // a regime left within the step); else (the start from rest) the J at the start state.
      const int near = acts_[i]->nearest_linear_regime(y_.data() + kActuatorStates * i);
      activate_regime(i, fast_->has(2 * i + 1, near) ? near : -1);
    } else {
      activate_regime(i, key[static_cast<std::size_t>(i)]);
    }
  }
  return exponential_rk_pass(all, std::max(n_base, solver_opts_.exp_rk_local_steps_per_macro_step), false, key);
}

bool PlantSystem::advance_exponential(bool all) {
  std::array<int, 2> key{};
  for (int i = 0; i < n_act_; ++i) {
    const double* x = y_.data() + kActuatorStates * i;
    key[static_cast<std::size_t>(i)] = acts_[i]->fast_linear_regime(x);
    if (key[static_cast<std::size_t>(i)] < 0) return false;
    auto offset = [&](const std::vector<int>& b) {
      std::vector<int> g(b);
      for (int& q : g) q += kActuatorStates * i;
      return g;
    };
    // The electrical block is linear with constant coefficients over a test (R at the winding
    // temperature of its first regime; the drift stays in the slow partition): built once.
    if (!fast_->has(2 * i, 0))
      fast_->define(2 * i, 0, offset(kElectricalBlock), fast_jacobian(i, y_.data(), kElectricalBlock));
    fast_->activate(2 * i, 0);
    const int mk = key[static_cast<std::size_t>(i)];
    if (!fast_->has(2 * i + 1, mk))
      fast_->define(2 * i + 1, mk, offset(kMechanicalBlock), fast_jacobian(i, y_.data(), kMechanicalBlock));
    fast_->activate(2 * i + 1, mk);
  }
  // Fixed slow steps that land on every output point (MRIStep's dense output is not used: the
  // outputs are step ends): h / (n_sub) per macro step, h / (n_acq n_sub) where the acquisition
  // points are needed.
  const double t0 = t_k_, t1 = t_k_ + h_;
  const int per_out = mri_substeps_;
  const int n_seg = all ? acq_per_step_ : 1;
  mri_->reset(t0, y_.data(), h_ / static_cast<double>(n_seg * per_out), t1);
  ++restarts_;
  for (int seg = 1; seg <= n_seg; ++seg) {
    const int j = all ? seg : acq_per_step_;
    double* o = outs_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(n_);
    for (int m = 0; m < per_out; ++m) mri_->step(o);
    project(o);
    for (int i = 0; i < n_act_; ++i)
      if (acts_[i]->fast_linear_regime(o + kActuatorStates * i) != key[static_cast<std::size_t>(i)]) return false;
  }
  return true;
}

void PlantSystem::advance_switching(std::uint64_t k) {
  aero_ = k >= load_step_index_ ? load_force_ : 0.0;
  struct Edge {
    double t;
    int act, phase;
    double q;
  };
  std::vector<Edge> edges;
  edges.reserve(12);
  std::vector<double> left(y_);
  for (int n = 0; n < pwm_per_step_; ++n) {
    const std::uint64_t pwm_index = k * static_cast<std::uint64_t>(pwm_per_step_) + static_cast<std::uint64_t>(n);
    const double tp0 = static_cast<double>(pwm_index) * t_pwm_;
    const double tp1 = static_cast<double>(pwm_index + 1) * t_pwm_;
    const bool in_window = pwm_index / static_cast<std::uint64_t>(pwm_per_acq_) >= acq_first_ &&
                           pwm_index / static_cast<std::uint64_t>(pwm_per_acq_) < acq_end_;
    if (pwm_index % static_cast<std::uint64_t>(pwm_per_acq_) == 0 && in_window) {
      // NOLINTNEXTLINE(bugprone-integer-division): the acquisition sample's index, exact (remainder 0 above)
      const double ts = static_cast<double>(pwm_index / static_cast<std::uint64_t>(pwm_per_acq_)) / f_acq_;
      for (int i = 0; i < n_act_; ++i) acts_[i]->acquire(ts, actuator_state(i), rod_force(i));
    }
    edges.clear();
    for (int i = 0; i < n_act_; ++i) {
      const Vec3 d = acts_[i]->pwm_period_start(tp0, actuator_state(i));
      std::array<double, 3> q0{};
      for (int j = 0; j < 3; ++j) {
        q0[static_cast<std::size_t>(j)] = d[j] > 0.0 ? 1.0 : 0.0;
        if (d[j] > 0.0 && d[j] < 1.0) {
          edges.push_back({tp0 + 0.5 * d[j] * t_pwm_, i, j, 0.0});
          edges.push_back({tp1 - 0.5 * d[j] * t_pwm_, i, j, 1.0});
        }
      }
      acts_[i]->set_pole_states(q0);
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
      return std::tie(a.t, a.act, a.phase) < std::tie(b.t, b.act, b.phase);
    });
    double t = tp0;
    auto piece = [&](double te) {
      if (te <= t) return;
      left = y_;
      erk_->integrate_piece(t, te, y_.data());
      if (in_window)
        for (int i = 0; i < n_act_; ++i)
          acts_[i]->accumulate_truth(te - t, left.data() + kActuatorStates * i, y_.data() + kActuatorStates * i);
      t = te;
    };
    for (const Edge& e : edges) {
      piece(std::min(e.t, tp1));
      acts_[e.act]->set_pole(e.phase, e.q);
    }
    piece(tp1);
    restarts_ += static_cast<long>(edges.size()) + 1;
  }
}

void PlantSystem::power_sample(const double* y, double& p_in, double& p_cu, double& p_fric, double& p_eff,
                               double& p_damp, double& p_load) const {
  p_in = p_cu = p_fric = p_eff = p_damp = 0.0;
  for (int i = 0; i < n_act_; ++i) {
    const double* x = y + kActuatorStates * i;
    const PowerFlows f = acts_[i]->power_flows(x, attachment(i, y));
    p_in += f.electrical_input_w;
    p_cu += f.copper_w;
    p_fric += f.friction_w;
    p_eff += f.efficiency_w;
    p_damp += f.backlash_damping_w;
    const double dv = acts_[i]->rod_velocity_mps(x) - y[n_ - 1];
    p_damp += surface_.damping_ns_per_m * dv * dv;
  }
  p_load = aero_ * y[n_ - 1];
}

double PlantSystem::stored_energy(const double* y) const {
  double e = 0.5 * surface_.mass_kg * y[n_ - 1] * y[n_ - 1];
  for (int i = 0; i < n_act_; ++i) {
    const double* x = y + kActuatorStates * i;
    e += acts_[i]->power_flows(x, attachment(i, y)).stored_j;
    const double dx = acts_[i]->rod_position_m(x) - y[n_ - 2];
    e += 0.5 * surface_.stiffness_n_per_m * dx * dx;
  }
  return e;
}

void PlantSystem::energy_segment(double dt, const double* yl, const double* yr) {
  double a[6], b[6];
  power_sample(yl, a[0], a[1], a[2], a[3], a[4], a[5]);
  power_sample(yr, b[0], b[1], b[2], b[3], b[4], b[5]);
  energy_.electrical_input_j += 0.5 * dt * (a[0] + b[0]);
  energy_.copper_loss_j += 0.5 * dt * (a[1] + b[1]);
  energy_.friction_loss_j += 0.5 * dt * (a[2] + b[2]);
  energy_.efficiency_loss_j += 0.5 * dt * (a[3] + b[3]);
  energy_.damping_loss_j += 0.5 * dt * (a[4] + b[4]);
  energy_.load_work_j += 0.5 * dt * (a[5] + b[5]);
}

SolverStats PlantSystem::stats() const {
  SolverStats s;
  if (cvode_) {
    s.steps = cvode_->steps();
    s.rhs_evals = cvode_->rhs_evals();
    s.error_test_failures = cvode_->error_test_failures();
    s.jacobian_evals = cvode_->jacobian_evals();
    s.linear_setups = cvode_->linear_setups();
  } else if (imex_) {
    s.steps = imex_->steps();
    s.rhs_evals = imex_->rhs_evals();
    s.error_test_failures = imex_->error_test_failures();
    s.jacobian_evals = imex_->jacobian_evals();
    s.linear_setups = imex_->linear_setups();
  } else {
    s.steps = erk_->steps();
    s.rhs_evals = erk_->rhs_evals();
    s.error_test_failures = erk_->error_test_failures();
  }
  if (exprk_) {
    s.exp_rk_local_macro_steps = local_macro_steps_;
    s.steps += exprk_->steps();
    s.rhs_evals += exprk_->residual_evals();
    s.erk_fallback_macro_steps = fallbacks_;
  }
  if (mri_) {
    s.steps += mri_->steps();
    s.rhs_evals += mri_->rhs_evals();
    s.erk_fallback_macro_steps = fallbacks_;
  }
  s.restarts = restarts_;
  return s;
}

}  // namespace phm::plant::detail
