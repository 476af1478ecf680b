// RAII wrappers over the two SUNDIALS integrators the plant uses: CVODE BDF with a dense direct
// solver (averaged level: smooth, stiff) and ARKODE ERKStep (switching level: integrated from PWM
// edge to PWM edge). Every SUNDIALS object is owned by a unique_ptr whose deleter is its C free
// function; every call is checked and a failure throws std::runtime_error with the return code.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace phm::plant::detail {

// y' = f(t, y); returns 0 on success, >0 recoverable, <0 fatal.
using RhsFn = int (*)(double t, const double* y, double* ydot, void* user) noexcept;

struct ContextDeleter { void operator()(SUNContext c) const { SUNContext_Free(&c); } };
struct VectorDeleter { void operator()(N_Vector v) const { N_VDestroy(v); } };
struct MatrixDeleter { void operator()(SUNMatrix m) const { SUNMatDestroy(m); } };
struct LinSolDeleter { void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); } };
struct CvodeDeleter { void operator()(void* m) const; };
struct ErkDeleter { void operator()(void* m) const; };

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;
using ErkPtr = std::unique_ptr<void, ErkDeleter>;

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

 private:
  struct Shim { RhsFn f; void* user; };
  static int rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  int n_;
  Shim shim_;
  ContextPtr ctx_;
  VectorPtr y_, atol_;
  MatrixPtr a_;
  LinSolPtr ls_;
  CvodePtr mem_;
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
  long steps() const;
  long rhs_evals() const;
  long error_test_failures() const;

 private:
  struct Shim { RhsFn f; void* user; };
  static int rhs(double t, N_Vector y, N_Vector yd, void* shim) noexcept;
  int n_;
  Shim shim_;
  ContextPtr ctx_;
  VectorPtr y_, atol_;
  ErkPtr mem_;
  double h_last_ = 0.0;
};

}  // namespace phm::plant::detail
