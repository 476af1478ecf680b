// The fixed-step exponential Runge-Kutta methods of the fast path (plant_sim/src/exponential_rk.hpp):
// exact for a linear problem with constant forcing (every order, any step), their classical order
// of convergence on a stiff nonlinear problem (the error ratio under step halving), and the
// continuous extension between step ends.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "exponential_rk.hpp"

namespace phm::plant::detail {
namespace {

// y' = J y + N(t, y) with J = diag(-2000, -3) (slot 0: both rows), and N chosen per test.
struct Problem {
  ExponentialPartition lin{3};
  Problem() {
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(2, 2);
    j(0, 0) = -2000.0;
    j(1, 1) = -3.0;
    j(0, 1) = 40.0;  // a coupling, so that the block is not diagonal
    lin.define(0, 0, {0, 1}, j);
    lin.activate(0, 0);  // row 2 is outside every block: y2' = N_2
  }
};

int constant_forcing(double, const double*, double* n, void*) noexcept {
  n[0] = 5.0;
  n[1] = -1.0;
  n[2] = 2.0;
  return 0;
}

// Nonlinear, smooth, time-dependent N on top of the stiff J. The classical orders hold when N is
// smooth along the solution, i.e. when the stiff component y0 (whose initial layer decays at
// 2000 s^-1) does not feed N; with stiff feedback into N explicit exponential RK methods lose
// order (Hochbruck and Ostermann 2005: Cox-Matthews' ETD4 has stiff order 2, Krogstad's 3), which
// is why the plant's accuracy is measured on the plant (fast_path_test.cpp), not inferred from here.
int nonlinear(double t, const double* y, double* n, void*) noexcept {
  n[0] = 30.0 * std::sin(y[1]) + 10.0 * std::cos(2.0 * t);
  n[1] = -y[1] * y[2] + std::cos(t);
  n[2] = -0.5 * y[1] * y[1] + std::sin(3.0 * t) * y[2];
  return 0;
}

std::vector<double> integrate(int order, ExponentialRk::Residual f, double h, double t_end, std::vector<double> y) {
  Problem p;
  ExponentialRk rk(3, order, f, nullptr, &p.lin);
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int k = 0; k < n; ++k) EXPECT_EQ(0, rk.step(k * h, h, y.data()));
  EXPECT_EQ(rk.steps(), n);
  return y;
}

TEST(ExponentialRk, EveryOrderIsExactForALinearProblemWithConstantForcing) {
  // Closed form of y' = J y + b: y(t) = e^{tJ} y0 + J^{-1} (e^{tJ} - I) b for the block, y0 + b t for row 2.
  Eigen::Matrix2d j;
  j << -2000.0, 40.0, 0.0, -3.0;
  const Eigen::Vector2d b(5.0, -1.0), y0(1.0, 2.0);
  const double t = 0.3;
  const Eigen::Matrix2d e = (Eigen::Matrix2d() << std::exp(-2000.0 * t),
                             40.0 * (std::exp(-3.0 * t) - std::exp(-2000.0 * t)) / (2000.0 - 3.0), 0.0,
                             std::exp(-3.0 * t))
                                .finished();
  const Eigen::Vector2d exact = e * y0 + j.inverse() * (e - Eigen::Matrix2d::Identity()) * b;
  for (int order = 1; order <= 4; ++order) {
    for (double h : {0.1, 0.01}) {  // steps 200x and 20x the stiff time constant
      const std::vector<double> y = integrate(order, constant_forcing, h, t, {1.0, 2.0, 0.5});
      EXPECT_NEAR(y[0], exact[0], 1e-12 * std::abs(exact[0]) + 1e-14) << order << " " << h;
      EXPECT_NEAR(y[1], exact[1], 1e-12 * std::abs(exact[1])) << order << " " << h;
      EXPECT_NEAR(y[2], 0.5 + 2.0 * t, 1e-12) << order << " " << h;
    }
  }
}

// Observed order log2(e(h) / e(h/2)) at steps far above the stiff time constant (h |lambda| = 10..20),
// against a reference of the order-4 method at h/64.
TEST(ExponentialRk, ConvergesWithItsClassicalOrderOnAStiffNonlinearProblem) {
  const std::vector<double> y0{0.3, 1.0, 0.7};
  const double t_end = 0.4;
  const std::vector<double> ref = integrate(4, nonlinear, 0.01 / 64, t_end, y0);
  for (int order = 1; order <= 4; ++order) {
    auto err = [&](double h) {
      const std::vector<double> y = integrate(order, nonlinear, h, t_end, y0);
      double e = 0;
      for (int i = 0; i < 3; ++i)
        e = std::max(e, std::abs(y[static_cast<std::size_t>(i)] - ref[static_cast<std::size_t>(i)]));
      return e;
    };
    const double e1 = err(0.01), e2 = err(0.005);
    const double observed = std::log2(e1 / e2);
    EXPECT_GT(observed, order - 0.35) << "order " << order << ": errors " << e1 << " " << e2;
    EXPECT_LT(observed, order + 0.8) << "order " << order << ": errors " << e1 << " " << e2;
  }
}

// The continuous extension: at theta = 1 it is the step's end, bit for bit; in between, it is as
// accurate as a step of that length to within the method's order-2 interpolation error.
TEST(ExponentialRk, ContinuousExtensionMatchesTheStepEndAndInterpolates) {
  for (int order = 2; order <= 4; ++order) {
    Problem p;
    ExponentialRk rk(3, order, nonlinear, nullptr, &p.lin);
    std::vector<double> y{0.3, 1.0, 0.7}, mid(3), end(3);
    ASSERT_EQ(0, rk.step(0.0, 0.002, y.data()));
    ASSERT_EQ(0, rk.dense(1.0, end.data()));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(end[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(i)]);
    ASSERT_EQ(0, rk.dense(0.5, mid.data()));
    const std::vector<double> direct = integrate(4, nonlinear, 0.001 / 16, 0.001, {0.3, 1.0, 0.7});
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(mid[static_cast<std::size_t>(i)], direct[static_cast<std::size_t>(i)], 2e-6) << order << " " << i;
  }
}

TEST(ExponentialRk, RefusesAnOrderItDoesNotHave) {
  Problem p;
  EXPECT_THROW(ExponentialRk(3, 0, nonlinear, nullptr, &p.lin), std::invalid_argument);
  EXPECT_THROW(ExponentialRk(3, 5, nonlinear, nullptr, &p.lin), std::invalid_argument);
}

}  // namespace
}  // namespace phm::plant::detail
