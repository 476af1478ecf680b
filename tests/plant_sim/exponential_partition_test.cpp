// The exact inner solver of the experimental exponential partition (plant_sim/src/
// exponential_partition.hpp) against closed forms: y' = lambda y + a + b s for a stiff scalar
// block, y' = a + b s for a row outside every block, and a 2x2 rotation-damping block against
// Eigen's matrix exponential.
#include <cmath>

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "exponential_partition.hpp"

namespace phm::plant::detail {
namespace {

TEST(ExponentialPartition, ScalarStiffBlockAndFreeRowMatchTheClosedForm) {
  ExponentialPartition p(2);
  const double lambda = -3.0e4;  // like the current-sensor filter pole
  Eigen::MatrixXd j(1, 1);
  j(0, 0) = lambda;
  p.define(0, 0, {0}, j);
  p.activate(0, 0);
  const double t0 = 0.25, h = 1.0e-4, tscale = 2.0e-4;
  const double f0[2] = {3.0, -2.0}, f1[2] = {50.0, 7.0};  // p(t) = f0 + f1 (t - t0) / tscale
  const double* forcing[2] = {f0, f1};
  double y[2] = {1.5, 0.5};
  ASSERT_EQ(0, p.evolve(t0, t0 + h, t0, tscale, forcing, 2, y));
  const double a = f0[0], b = f1[0] / tscale, e = std::exp(lambda * h);
  const double exact0 = e * 1.5 + a * (e - 1.0) / lambda + b * (e - 1.0 - lambda * h) / (lambda * lambda);
  EXPECT_NEAR(y[0], exact0, 1e-12 * std::abs(exact0) + 1e-15);
  const double exact1 = 0.5 + f0[1] * h + f1[1] / tscale * h * h / 2.0;
  EXPECT_NEAR(y[1], exact1, 1e-14);
  double jy[2];
  p.apply(y, jy);
  EXPECT_DOUBLE_EQ(jy[0], lambda * y[0]);
  EXPECT_EQ(jy[1], 0.0);
}

TEST(ExponentialPartition, MatrixBlockWithoutForcingIsTheMatrixExponential) {
  ExponentialPartition p(3);
  Eigen::MatrixXd j(2, 2);
  j << -2000.0, 19900.0, -19900.0, -2000.0;  // the backlash contact mode's eigenvalues
  p.define(1, 7, {0, 2}, j);
  p.activate(1, 7);
  const double f0[3] = {0.0, 0.0, 0.0};
  const double* forcing[1] = {f0};
  double y[3] = {1.0, 4.0, -2.0};
  ASSERT_EQ(0, p.evolve(0.0, 3.0e-4, 0.0, 3.0e-4, forcing, 1, y));
  const Eigen::MatrixXd e = (3.0e-4 * j).exp();
  EXPECT_NEAR(y[0], e(0, 0) * 1.0 + e(0, 1) * -2.0, 1e-12);
  EXPECT_NEAR(y[2], e(1, 0) * 1.0 + e(1, 1) * -2.0, 1e-12);
  EXPECT_EQ(y[1], 4.0);  // outside the block, no forcing
  EXPECT_THROW(p.activate(1, 8), std::logic_error);
  EXPECT_THROW(p.define(0, 0, {0, 5}, j), std::invalid_argument);
}

}  // namespace
}  // namespace phm::plant::detail
