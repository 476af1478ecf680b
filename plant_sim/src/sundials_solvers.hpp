// RAII wrappers over the SUNDIALS integrators the plant uses: CVODE BDF with a dense direct
// solver (averaged level cross-check), ARKODE ERKStep (reference of the averaged level; switching
// level, integrated from PWM edge to PWM edge), ARKODE ARKStep IMEX with a dense direct solver
// (averaged level, kArkImex) and ARKODE MRIStep with a custom inner stepper
// that integrates a linear fast partition exactly (averaged level, kExponentialMri). Every SUNDIALS object is owned by a unique_ptr whose deleter is its C free
// function; every call is checked and a failure throws std::runtime_error with the return code.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <arkode/arkode_mristep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace phm::plant::detail {

// y' = f(t, y); returns 0 on success, >0 recoverable, <0 fatal.
using RhsFn = int (*)(double t, const double* y, double* ydot, void* user) noexcept;

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* m) const;
};
struct ErkDeleter {
  void operator()(void* m) const;
};
struct MriDeleter {
  void operator()(void* m) const;
};
struct ArkDeleter {
  void operator()(void* m) const;
};
struct InnerStepperDeleter {
  void operator()(void* s) const;
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;
using ErkPtr = std::unique_ptr<void, ErkDeleter>;
using MriPtr = std::unique_ptr<void, MriDeleter>;
using ArkPtr = std::unique_ptr<void, ArkDeleter>;
using InnerStepperPtr = std::unique_ptr<void, InnerStepperDeleter>;

void check(int rc, const char* call);

class CvodeSolver {
 public:
  CvodeSolver(int n, RhsFn f, void* user, double t0, const double* y0, double rtol, const std::vector<double>& atol);
  // Restart from (t, y): needed after a discontinuity of the right-hand side's inputs.
  void reinit(double t, const double* y);
  // Integrates to tout without stepping past tstop; y receives y(tout).
  void advance(double tout, double tstop, double* y);
  long steps() const;
  long rhs_evals() const;
  long error_test_failures() const;
  // Jacobian evaluations, linear-solver setups (LU factorisations), nonlinear iterations; all
  // counters are cumulative over reinit() (CVodeReInit resets CVODE's own).
  long jacobian_evals() const;
  long linear_setups() const;
  long nonlinear_iters() const;

 private:
  struct Shim {
    RhsFn f;
    void* user;
  };
  static int rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  struct Counts {
    long steps = 0, rhs = 0, etf = 0, jac = 0, setups = 0, nni = 0;
  };
  Counts current() const;
  int n_;
  Shim shim_;
  ContextPtr ctx_;
  VectorPtr y_, atol_;
  MatrixPtr a_;
  LinSolPtr ls_;
  CvodePtr mem_;
  Counts base_;
};

class ErkSolver {
 public:
  // second_order: Heun-Euler 2(1) (short PWM pieces), else Bogacki-Shampine 3(2).
  ErkSolver(int n, RhsFn f, void* user, double t0, const double* y0, double rtol, const std::vector<double>& atol,
            bool second_order = false);
  // Integrates one smooth piece [t0, t1] from y (in/out), restarting the method at t0 (the
  // right-hand side changed there: a PWM edge).
  void integrate_piece(double t0, double t1, double* y);
  // Restart at (t, y) after a discontinuity, then continue with advance() (no restart).
  // tstop bounds the steps until the next discontinuity; outputs before it are interpolated.
  void reset(double t, const double* y, double tstop);
  void advance(double tout, double* y);
  // h > 0: fixed steps of h (no error control) from the next reset on; 0: adaptive again.
  void set_fixed_step(double h);
  long steps() const;
  long rhs_evals() const;
  long error_test_failures() const;

 private:
  struct Shim {
    RhsFn f;
    void* user;
  };
  static int rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  int n_;
  Shim shim_;
  ContextPtr ctx_;
  VectorPtr y_, atol_;
  ErkPtr mem_;
  double h_fixed_ = 0.0;
  double h_last_ = 0.0;
};

// Writes the (constant) Jacobian of the implicit part into a zeroed n x n column-major matrix.
using JacFillFn = void (*)(double* a, void* user) noexcept;

// ARKODE ARKStep additive Runge-Kutta (IMEX): y' = fe(t, y) + fi(t, y) with fi linear in y and a
// time-independent Jacobian (ARKStepSetLinear), dense direct linear solver (SUNLinSol_Dense on a
// SUNDenseMatrix) and a user Jacobian. order 3: ARK3(2)4L-SA, 4: ARK4(3)6L-SA, 5: ARK5(4)8L-SA.
class ArkImexSolver {
 public:
  ArkImexSolver(int n, RhsFn fe, RhsFn fi, JacFillFn jac, void* user, double t0, const double* y0, double rtol,
                const std::vector<double>& atol, int order);
  // Restart at (t, y) after a discontinuity (one-step method: no history is lost); tstop bounds
  // the steps. jacobian_changed: the implicit part's J differs from the last one read.
  void reset(double t, const double* y, double tstop, bool jacobian_changed);
  void advance(double tout, double* y);
  long steps() const;
  long rhs_evals() const;  // fe + fi evaluations
  long error_test_failures() const;
  long linear_setups() const;
  long jacobian_evals() const;

 private:
  struct Shim {
    RhsFn fe;
    RhsFn fi;
    JacFillFn jac;
    void* user;
  };
  static int rhs_e(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  static int rhs_i(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  static int jac(double t, N_Vector y, N_Vector fy, SUNMatrix j, void* shim, N_Vector, N_Vector, N_Vector) noexcept;
  int n_;
  Shim shim_;
  ContextPtr ctx_;
  VectorPtr y_, atol_;
  MatrixPtr a_;
  LinSolPtr ls_;
  ArkPtr mem_;
  double h_last_ = 0.0;
  bool jac_forced_ = false;
};

// The fast partition of a multirate split f(t, y) = f_slow(t, y) + J y: MRIStep's inner problem
// y' = J y + sum_k forcing[k] ((t - tshift) / tscale)^k, which the implementation solves exactly.
class LinearFastPartition {
 public:
  virtual ~LinearFastPartition() = default;
  // y (in/out): from y(t0) to y(t1). Returns 0, or <0 on failure (noexcept boundary to C).
  virtual int evolve(double t0, double t1, double tshift, double tscale, const double* const* forcing, int nforcing,
                     double* y) noexcept = 0;
  // jy = J y.
  virtual void apply(const double* y, double* jy) const noexcept = 0;
};

class MriSolver {
 public:
  // slow: f_slow = f - J y. Explicit MRI-GARK-ERK33a (third order) with a fixed slow step.
  MriSolver(int n, RhsFn slow, void* user, LinearFastPartition* fast, double t0, const double* y0);
  // Restart at (t, y) with slow step h_slow; no step goes past tstop.
  void reset(double t, const double* y, double h_slow, double tstop);
  // One slow step; y receives the state at its end, which is returned. (MRIStep's dense output
  // between slow steps is not used: outputs are taken at step ends.)
  double step(double* y);
  long steps() const;
  long rhs_evals() const;

 private:
  struct Shim {
    RhsFn f;
    void* user;
  };
  static int rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  static int inner_evolve(MRIStepInnerStepper s, double t0, double tout, N_Vector y);
  static int inner_full_rhs(MRIStepInnerStepper s, double t, N_Vector y, N_Vector f, int mode);
  static int inner_reset(MRIStepInnerStepper s, double t, N_Vector y);
  int n_;
  Shim shim_;
  LinearFastPartition* fast_;
  ContextPtr ctx_;
  VectorPtr y_;
  InnerStepperPtr stepper_;
  MriPtr mem_;
  std::vector<const double*> forcing_;
  double tstop_ = 0.0;
};

}  // namespace phm::plant::detail
