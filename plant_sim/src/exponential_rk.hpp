// Fixed-step explicit exponential Runge-Kutta methods for y' = J y + N(t, y), J the stiff linear
// part held in an ExponentialPartition (exact propagation by phi functions of h J), N = f - J y
// the rest, evaluated by the caller's function (Hochbruck and Ostermann, "Exponential
// integrators", Acta Numerica 19, 2010, section 2.3). Every stage and the final combination are
// a propagation with a polynomial forcing p(s) = sum_m g_m s^m (ExponentialPartition::evolve_terms,
// which also lets stages of equal length share the term e^{h'J} y0 + h' phi_1 N0):
//
//   evolve(y0, h', g) = e^{h'J} y0 + sum_m m! h'^{m+1} phi_{m+1}(h'J) g_m.
//
// order 1, exponential Euler:            y1 = evolve(y0, h, [N0])
// order 2, ETD2RK (Cox and Matthews, J. Comput. Phys. 176, 2002, eq. 22):
//   a = evolve(y0, h, [N0]);  y1 = evolve(y0, h, [N0, (N(a) - N0) / h])
// order 3, ETD3RK (Cox and Matthews, eq. 26-27): stages at h/2 and h, final forcing the quadratic
//   through (0, N0), (h/2, Na), (h, Nb):
//   a = evolve(y0, h/2, [N0]);  b = evolve(y0, h, [2 Na - N0]);
//   y1 = evolve(y0, h, [N0, (-3 N0 + 4 Na - Nb) / h, 2 (N0 - 2 Na + Nb) / h^2])
// order 4, ETDRK4-B (Krogstad, J. Comput. Phys. 203, 2005):
//   a = evolve(y0, h/2, [N0]);  b = evolve(y0, h/2, [N0, 4 (Na - N0) / h]);
//   c = evolve(y0, h, [N0, 2 (Nb - N0) / h]);
//   y1 = evolve(y0, h, [N0, (-3 N0 + 2 Na + 2 Nb - Nc) / h, 2 (N0 - Na - Nb + Nc) / h^2])
// (classical orders for N smooth along the solution; with stiff feedback into N they reduce,
// Hochbruck and Ostermann 2005; with J exact the stiff modes are propagated without a step limit). Dense output inside a step: the final forcing polynomial evolved from y0 to t + theta h
// (the exact solution of y' = J y + p, p the step's polynomial model of N): order 2 for the
// order-2 method, at least 2 for the higher ones.
// Internal to plant_sim.
#pragma once

#include <vector>

#include "exponential_partition.hpp"

namespace phm::plant::detail {

class ExponentialRk {
 public:
  // N(t, y): returns 0, or non-zero for a failure (non-finite values).
  using Residual = int (*)(double t, const double* y, double* n, void* user) noexcept;

  ExponentialRk(int n, int order, Residual residual, void* user, ExponentialPartition* linear);

  // One step [t, t + h], y in place. Returns 0, or non-zero (the residual or evolve failed; y is
  // then unspecified).
  int step(double t, double h, double* y) noexcept;
  // After a successful step(): the continuous extension at t + theta h, theta in (0, 1].
  int dense(double theta, double* out) noexcept;

  int order() const { return order_; }
  long steps() const { return steps_; }
  long residual_evals() const { return residual_evals_; }

 private:
  int eval(double t, const double* y, std::vector<double>& out) noexcept;
  // out (+)= [y0 propagated] + forcing terms [m_from, m_to) of g_ over h (ExponentialPartition::evolve_terms).
  int terms(double h, bool from_y0, int m_from, int m_to, bool add, double* out) noexcept;

  int n_, order_;
  Residual residual_;
  void* user_;
  ExponentialPartition* lin_;
  double h_ = 0.0;  // the last step's length (dense output)
  int nforcing_ = 0;
  std::vector<double> y0_, n0_, na_, nb_, nc_, stage_, base_;
  std::vector<double> g_[ExponentialPartition::kMaxForcing];
  long steps_ = 0, residual_evals_ = 0;
};

}  // namespace phm::plant::detail
