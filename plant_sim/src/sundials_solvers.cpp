// SUNDIALS 6.x wrappers (see sundials_solvers.hpp).

#include "sundials_solvers.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace phm::plant::detail {

void CvodeDeleter::operator()(void* m) const { CVodeFree(&m); }
void ErkDeleter::operator()(void* m) const { ERKStepFree(&m); }
void MriDeleter::operator()(void* m) const { MRIStepFree(&m); }
void ArkDeleter::operator()(void* m) const { ARKStepFree(&m); }
void InnerStepperDeleter::operator()(void* s) const {
  auto st = static_cast<MRIStepInnerStepper>(s);
  MRIStepInnerStepper_Free(&st);
}

void check(int rc, const char* call) {
  if (rc < 0) throw std::runtime_error(std::string("SUNDIALS ") + call + " failed with code " + std::to_string(rc));
}

namespace {
ContextPtr make_context() {
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  return ContextPtr(ctx);
}
VectorPtr make_vector(int n, const double* init, SUNContext ctx) {
  N_Vector v = N_VNew_Serial(n, ctx);
  if (!v) throw std::runtime_error("N_VNew_Serial failed");
  std::memcpy(N_VGetArrayPointer(v), init, sizeof(double) * static_cast<std::size_t>(n));
  // N_VEnableFusedOps_Serial was measured: no gain at n = 18..34.
  return VectorPtr(v);
}
}  // namespace

int CvodeSolver::rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept {
  auto* s = static_cast<Shim*>(shim);
  return s->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), s->user);
}

CvodeSolver::CvodeSolver(int n, RhsFn f, void* user, double t0, const double* y0, double rtol,
                         const std::vector<double>& atol)
    : n_(n), shim_{f, user}, ctx_(make_context()) {
  y_ = make_vector(n, y0, ctx_.get());
  atol_ = make_vector(n, atol.data(), ctx_.get());
  mem_.reset(CVodeCreate(CV_BDF, ctx_.get()));
  if (!mem_) throw std::runtime_error("CVodeCreate failed");
  check(CVodeInit(mem_.get(), &CvodeSolver::rhs, t0, y_.get()), "CVodeInit");
  check(CVodeSVtolerances(mem_.get(), rtol, atol_.get()), "CVodeSVtolerances");
  check(CVodeSetUserData(mem_.get(), &shim_), "CVodeSetUserData");
  a_.reset(SUNDenseMatrix(n, n, ctx_.get()));
  ls_.reset(SUNLinSol_Dense(y_.get(), a_.get(), ctx_.get()));
  if (!a_ || !ls_) throw std::runtime_error("dense matrix / linear solver creation failed");
  check(CVodeSetLinearSolver(mem_.get(), ls_.get(), a_.get()), "CVodeSetLinearSolver");
  check(CVodeSetMaxNumSteps(mem_.get(), 200000), "CVodeSetMaxNumSteps");
  check(CVodeSetMaxOrd(mem_.get(), 5), "CVodeSetMaxOrd");
}

void CvodeSolver::reinit(double t, const double* y) {
  const Counts c = current();
  base_.steps += c.steps;
  base_.rhs += c.rhs;
  base_.etf += c.etf;
  base_.jac += c.jac;
  base_.setups += c.setups;
  base_.nni += c.nni;
  std::memcpy(N_VGetArrayPointer(y_.get()), y, sizeof(double) * static_cast<std::size_t>(n_));
  check(CVodeReInit(mem_.get(), t, y_.get()), "CVodeReInit");
}

void CvodeSolver::advance(double tout, double tstop, double* y) {
  check(CVodeSetStopTime(mem_.get(), tstop), "CVodeSetStopTime");
  double tret = 0.0;
  check(CVode(mem_.get(), tout, y_.get(), &tret, CV_NORMAL), "CVode");
  std::memcpy(y, N_VGetArrayPointer(y_.get()), sizeof(double) * static_cast<std::size_t>(n_));
}

CvodeSolver::Counts CvodeSolver::current() const {
  Counts c;
  long lin_rhs = 0;
  CVodeGetNumSteps(mem_.get(), &c.steps);
  CVodeGetNumRhsEvals(mem_.get(), &c.rhs);
  CVodeGetNumLinRhsEvals(mem_.get(), &lin_rhs);  // finite-difference Jacobian columns
  c.rhs += lin_rhs;
  CVodeGetNumErrTestFails(mem_.get(), &c.etf);
  CVodeGetNumJacEvals(mem_.get(), &c.jac);
  CVodeGetNumLinSolvSetups(mem_.get(), &c.setups);
  CVodeGetNumNonlinSolvIters(mem_.get(), &c.nni);
  return c;
}

long CvodeSolver::steps() const { return base_.steps + current().steps; }
long CvodeSolver::rhs_evals() const { return base_.rhs + current().rhs; }
long CvodeSolver::error_test_failures() const { return base_.etf + current().etf; }
long CvodeSolver::jacobian_evals() const { return base_.jac + current().jac; }
long CvodeSolver::linear_setups() const { return base_.setups + current().setups; }
long CvodeSolver::nonlinear_iters() const { return base_.nni + current().nni; }

int ErkSolver::rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept {
  auto* s = static_cast<Shim*>(shim);
  return s->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), s->user);
}

ErkSolver::ErkSolver(int n, RhsFn f, void* user, double t0, const double* y0, double rtol,
                     const std::vector<double>& atol, bool second_order)
    : n_(n), shim_{f, user}, ctx_(make_context()) {
  y_ = make_vector(n, y0, ctx_.get());
  atol_ = make_vector(n, atol.data(), ctx_.get());
  mem_.reset(ERKStepCreate(&ErkSolver::rhs, t0, y_.get(), ctx_.get()));
  if (!mem_) throw std::runtime_error("ERKStepCreate failed");
  check(ERKStepSVtolerances(mem_.get(), rtol, atol_.get()), "ERKStepSVtolerances");
  check(ERKStepSetUserData(mem_.get(), &shim_), "ERKStepSetUserData");
  check(ERKStepSetTableNum(mem_.get(), second_order ? ARKODE_HEUN_EULER_2_1_2 : ARKODE_BOGACKI_SHAMPINE_4_2_3),
        "ERKStepSetTableNum");
  check(ERKStepSetMaxNumSteps(mem_.get(), 100000), "ERKStepSetMaxNumSteps");
}

void ErkSolver::integrate_piece(double t0, double t1, double* y) {
  if (!(t1 > t0)) return;
  std::memcpy(N_VGetArrayPointer(y_.get()), y, sizeof(double) * static_cast<std::size_t>(n_));
  const double dt = t1 - t0;
  const double h0 = h_last_ > 0.0 ? std::min(dt, h_last_) : dt;
  check(ERKStepSetInitStep(mem_.get(), h0), "ERKStepSetInitStep");
  check(ERKStepReset(mem_.get(), t0, y_.get()), "ERKStepReset");
  check(ERKStepSetStopTime(mem_.get(), t1), "ERKStepSetStopTime");
  double tret = t0;
  check(ERKStepEvolve(mem_.get(), t1, y_.get(), &tret, ARK_NORMAL), "ERKStepEvolve");
  double hl = 0.0;
  ERKStepGetLastStep(mem_.get(), &hl);
  double hc = 0.0;
  ERKStepGetCurrentStep(mem_.get(), &hc);
  h_last_ = std::max(hl, hc);
  std::memcpy(y, N_VGetArrayPointer(y_.get()), sizeof(double) * static_cast<std::size_t>(n_));
}

void ErkSolver::reset(double t, const double* y, double tstop) {
  std::memcpy(N_VGetArrayPointer(y_.get()), y, sizeof(double) * static_cast<std::size_t>(n_));
  if (h_last_ > 0.0 && h_fixed_ == 0.0)
    check(ERKStepSetInitStep(mem_.get(), std::min(h_last_, tstop - t)), "ERKStepSetInitStep");
  check(ERKStepReset(mem_.get(), t, y_.get()), "ERKStepReset");
  check(ERKStepSetStopTime(mem_.get(), tstop), "ERKStepSetStopTime");
}

void ErkSolver::advance(double tout, double* y) {
  double tret = 0.0;
  check(ERKStepEvolve(mem_.get(), tout, y_.get(), &tret, ARK_NORMAL), "ERKStepEvolve");
  double hc = 0.0;
  ERKStepGetCurrentStep(mem_.get(), &hc);
  if (hc > 0.0 && h_fixed_ == 0.0) h_last_ = hc;
  std::memcpy(y, N_VGetArrayPointer(y_.get()), sizeof(double) * static_cast<std::size_t>(n_));
}

void ErkSolver::set_fixed_step(double h) {
  if (h == h_fixed_) return;
  check(ERKStepSetFixedStep(mem_.get(), h), "ERKStepSetFixedStep");
  h_fixed_ = h;
}

long ErkSolver::steps() const {
  long v = 0;
  ERKStepGetNumSteps(mem_.get(), &v);
  return v;
}
long ErkSolver::rhs_evals() const {
  long v = 0;
  ERKStepGetNumRhsEvals(mem_.get(), &v);
  return v;
}

}  // namespace phm::plant::detail

namespace phm::plant::detail {
long ErkSolver::error_test_failures() const {
  long v = 0;
  ERKStepGetNumErrTestFails(mem_.get(), &v);
  return v;
}
}  // namespace phm::plant::detail

namespace phm::plant::detail {

int MriSolver::rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept {
  auto* s = static_cast<Shim*>(shim);
  return s->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), s->user);
}

int MriSolver::inner_evolve(MRIStepInnerStepper st, double t0, double tout, N_Vector y) {
  void* content = nullptr;
  if (MRIStepInnerStepper_GetContent(st, &content) != 0 || content == nullptr) return -1;
  auto* self = static_cast<MriSolver*>(content);
  double tshift = 0.0, tscale = 1.0;
  N_Vector* forcing = nullptr;
  int nforcing = 0;
  if (MRIStepInnerStepper_GetForcingData(st, &tshift, &tscale, &forcing, &nforcing) != 0) return -1;
  self->forcing_.resize(static_cast<std::size_t>(nforcing));
  for (int k = 0; k < nforcing; ++k) self->forcing_[static_cast<std::size_t>(k)] = N_VGetArrayPointer(forcing[k]);
  return self->fast_->evolve(t0, tout, tshift, tscale, self->forcing_.data(), nforcing, N_VGetArrayPointer(y));
}

int MriSolver::inner_full_rhs(MRIStepInnerStepper st, double t, N_Vector y, N_Vector f, int mode) {
  (void)t;
  (void)mode;
  void* content = nullptr;
  if (MRIStepInnerStepper_GetContent(st, &content) != 0 || content == nullptr) return -1;
  static_cast<MriSolver*>(content)->fast_->apply(N_VGetArrayPointer(y), N_VGetArrayPointer(f));
  return 0;
}

int MriSolver::inner_reset(MRIStepInnerStepper st, double t, N_Vector y) {
  (void)st;
  (void)t;
  (void)y;
  return 0;  // the exact inner solution keeps no history
}

MriSolver::MriSolver(int n, RhsFn slow, void* user, LinearFastPartition* fast, double t0, const double* y0)
    : n_(n), shim_{slow, user}, fast_(fast), ctx_(make_context()) {
  y_ = make_vector(n, y0, ctx_.get());
  MRIStepInnerStepper st = nullptr;
  check(MRIStepInnerStepper_Create(ctx_.get(), &st), "MRIStepInnerStepper_Create");
  stepper_.reset(st);
  check(MRIStepInnerStepper_SetContent(st, this), "MRIStepInnerStepper_SetContent");
  check(MRIStepInnerStepper_SetEvolveFn(st, &MriSolver::inner_evolve), "MRIStepInnerStepper_SetEvolveFn");
  check(MRIStepInnerStepper_SetFullRhsFn(st, &MriSolver::inner_full_rhs), "MRIStepInnerStepper_SetFullRhsFn");
  check(MRIStepInnerStepper_SetResetFn(st, &MriSolver::inner_reset), "MRIStepInnerStepper_SetResetFn");
  mem_.reset(MRIStepCreate(&MriSolver::rhs, nullptr, t0, y_.get(), st, ctx_.get()));
  if (!mem_) throw std::runtime_error("MRIStepCreate failed");
  check(MRIStepSetUserData(mem_.get(), &shim_), "MRIStepSetUserData");
  MRIStepCoupling c = MRIStepCoupling_LoadTable(ARKODE_MRI_GARK_ERK33a);
  if (!c) throw std::runtime_error("MRIStepCoupling_LoadTable failed");
  const int rc = MRIStepSetCoupling(mem_.get(), c);
  MRIStepCoupling_Free(c);
  check(rc, "MRIStepSetCoupling");
  check(MRIStepSetMaxNumSteps(mem_.get(), 100000), "MRIStepSetMaxNumSteps");
}

void MriSolver::reset(double t, const double* y, double h_slow, double tstop) {
  std::memcpy(N_VGetArrayPointer(y_.get()), y, sizeof(double) * static_cast<std::size_t>(n_));
  check(MRIStepReset(mem_.get(), t, y_.get()), "MRIStepReset");
  check(MRIStepSetFixedStep(mem_.get(), h_slow), "MRIStepSetFixedStep");
  check(MRIStepSetStopTime(mem_.get(), tstop), "MRIStepSetStopTime");
  tstop_ = tstop;
}

double MriSolver::step(double* y) {
  double tret = 0.0;
  check(MRIStepEvolve(mem_.get(), tstop_, y_.get(), &tret, ARK_ONE_STEP), "MRIStepEvolve");
  std::memcpy(y, N_VGetArrayPointer(y_.get()), sizeof(double) * static_cast<std::size_t>(n_));
  return tret;
}

long MriSolver::steps() const {
  long v = 0;
  MRIStepGetNumSteps(mem_.get(), &v);
  return v;
}

long MriSolver::rhs_evals() const {
  long e = 0, i = 0;
  MRIStepGetNumRhsEvals(mem_.get(), &e, &i);
  return e + i;
}

}  // namespace phm::plant::detail

namespace phm::plant::detail {

int ArkImexSolver::rhs_e(double t, N_Vector y, N_Vector yd, void* shim) noexcept {
  auto* s = static_cast<Shim*>(shim);
  return s->fe(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), s->user);
}
int ArkImexSolver::rhs_i(double t, N_Vector y, N_Vector yd, void* shim) noexcept {
  auto* s = static_cast<Shim*>(shim);
  return s->fi(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), s->user);
}
int ArkImexSolver::jac(double, N_Vector, N_Vector, SUNMatrix j, void* shim, N_Vector, N_Vector, N_Vector) noexcept {
  auto* s = static_cast<Shim*>(shim);
  SUNMatZero(j);
  s->jac(SUNDenseMatrix_Data(j), s->user);
  return 0;
}

ArkImexSolver::ArkImexSolver(int n, RhsFn fe, RhsFn fi, JacFillFn jac_fill, void* user, double t0, const double* y0,
                             double rtol, const std::vector<double>& atol, int order)
    : n_(n), shim_{fe, fi, jac_fill, user}, ctx_(make_context()) {
  y_ = make_vector(n, y0, ctx_.get());
  atol_ = make_vector(n, atol.data(), ctx_.get());
  mem_.reset(ARKStepCreate(&ArkImexSolver::rhs_e, &ArkImexSolver::rhs_i, t0, y_.get(), ctx_.get()));
  if (!mem_) throw std::runtime_error("ARKStepCreate failed");
  check(ARKStepSVtolerances(mem_.get(), rtol, atol_.get()), "ARKStepSVtolerances");
  check(ARKStepSetUserData(mem_.get(), &shim_), "ARKStepSetUserData");
  check(ARKStepSetOrder(mem_.get(), order), "ARKStepSetOrder");
  a_.reset(SUNDenseMatrix(n, n, ctx_.get()));
  ls_.reset(SUNLinSol_Dense(y_.get(), a_.get(), ctx_.get()));
  if (!a_ || !ls_) throw std::runtime_error("dense matrix / linear solver creation failed");
  check(ARKStepSetLinearSolver(mem_.get(), ls_.get(), a_.get()), "ARKStepSetLinearSolver");
  check(ARKStepSetJacFn(mem_.get(), &ArkImexSolver::jac), "ARKStepSetJacFn");
  check(ARKStepSetLinear(mem_.get(), 0), "ARKStepSetLinear");  // fi = J y, J constant
  check(ARKStepSetJacEvalFrequency(mem_.get(), 1000000), "ARKStepSetJacEvalFrequency");
  check(ARKStepSetMaxNumSteps(mem_.get(), 100000), "ARKStepSetMaxNumSteps");
}

void ArkImexSolver::reset(double t, const double* y, double tstop, bool jacobian_changed) {
  std::memcpy(N_VGetArrayPointer(y_.get()), y, sizeof(double) * static_cast<std::size_t>(n_));
  if (h_last_ > 0.0) check(ARKStepSetInitStep(mem_.get(), std::min(h_last_, tstop - t)), "ARKStepSetInitStep");
  check(ARKStepReset(mem_.get(), t, y_.get()), "ARKStepReset");
  check(ARKStepSetStopTime(mem_.get(), tstop), "ARKStepSetStopTime");
  // J is re-read at the next linear-solver setup (forced at the first stage after a reset) only
  // when its evaluation is due: make it due now if J changed, else never (it is constant).
  if (jacobian_changed != jac_forced_) {
    check(ARKStepSetJacEvalFrequency(mem_.get(), jacobian_changed ? 1 : 1000000), "ARKStepSetJacEvalFrequency");
    jac_forced_ = jacobian_changed;
  }
}

void ArkImexSolver::advance(double tout, double* y) {
  double tret = 0.0;
  check(ARKStepEvolve(mem_.get(), tout, y_.get(), &tret, ARK_NORMAL), "ARKStepEvolve");
  double hc = 0.0;
  ARKStepGetCurrentStep(mem_.get(), &hc);
  if (hc > 0.0) h_last_ = hc;
  std::memcpy(y, N_VGetArrayPointer(y_.get()), sizeof(double) * static_cast<std::size_t>(n_));
}

long ArkImexSolver::steps() const {
  long v = 0;
  ARKStepGetNumSteps(mem_.get(), &v);
  return v;
}
long ArkImexSolver::rhs_evals() const {
  long e = 0, i = 0;
  ARKStepGetNumRhsEvals(mem_.get(), &e, &i);
  return e + i;
}
long ArkImexSolver::error_test_failures() const {
  long v = 0;
  ARKStepGetNumErrTestFails(mem_.get(), &v);
  return v;
}
long ArkImexSolver::jacobian_evals() const {
  long v = 0;
  ARKStepGetNumJacEvals(mem_.get(), &v);
  return v;
}
long ArkImexSolver::linear_setups() const {
  long v = 0;
  ARKStepGetNumLinSolvSetups(mem_.get(), &v);
  return v;
}

}  // namespace phm::plant::detail
