// Long-term prediction (Eq. 23, Eq. 25) against hand-computed crossing times: hard threshold, weighted
// percentiles, hazard zone, horizon, already-failed state.
#include "phm/prognostics/predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace phm::prognostics {
namespace {

constexpr Eigen::Index kN = 100;

// Every particle follows x(t) = x0 + B (τ² − τ_p²), τ = t / 100 h (no exponential term).
CurveSamples quadratic_curves(double b_per_tau2) {
  CurveSamples c;
  c.b = Eigen::ArrayXd::Constant(kN, b_per_tau2);
  c.c_ref = Eigen::ArrayXd::Zero(kN);
  c.hypothesis = Eigen::ArrayXi::Zero(kN);
  c.d = Eigen::ArrayXd::Constant(1, 0.5);
  c.probability = Eigen::ArrayXd::Ones(1);
  c.tau_ref = 2.0;
  c.origin_h = 0.0;
  c.time_scale_h = 100.0;
  return c;
}

// t at which x0 + B ((t/100)² − (t_p/100)²) = h.
double crossing_h(double x0, double b, double t_p, double h) {
  return 100.0 * std::sqrt((t_p / 100.0) * (t_p / 100.0) + (h - x0) / b);
}

TEST(Predictor, HardThresholdMatchesTheAnalyticCrossing) {
  const Predictor p(PredictorOptions{}, HazardZone{24.0, 24.0});
  const Eigen::ArrayXd level = Eigen::ArrayXd::Constant(kN, 10.0);
  const Eigen::ArrayXd rate = Eigen::ArrayXd::Ones(kN);
  const Eigen::ArrayXd weight = Eigen::ArrayXd::Constant(kN, 1.0 / kN);
  const Prediction r = p.predict(quadratic_curves(1.0), 200.0, level, rate, weight);
  const double rul = crossing_h(10.0, 1.0, 200.0, 24.0) - 200.0;  // Eq. 25
  ASSERT_EQ(r.status, PredictionStatus::kOk);
  for (const double v : {r.rul_h.p05, r.rul_h.p50, r.rul_h.p95}) {
    EXPECT_GE(v, rul - 1e-9);
    EXPECT_LE(v, rul + PredictorOptions{}.resolution_h);
  }
  EXPECT_EQ(r.failure_probability_now, 0.0);
}

TEST(Predictor, PercentilesUseTheWeightsNotTheParticleCount) {
  // Half of the particles grow twice as fast but carry only 10 % of the mass.
  const Predictor p(PredictorOptions{}, HazardZone{24.0, 24.0});
  const Eigen::ArrayXd level = Eigen::ArrayXd::Constant(kN, 10.0);
  Eigen::ArrayXd rate = Eigen::ArrayXd::Ones(kN);
  // NOLINTBEGIN(bugprone-integer-division): kN is even, kN / 2 the exact half
  Eigen::ArrayXd weight = Eigen::ArrayXd::Constant(kN, 0.9 / (kN / 2));
  rate.head(kN / 2).setConstant(2.0);
  weight.head(kN / 2).setConstant(0.1 / (kN / 2));
  // NOLINTEND(bugprone-integer-division)
  const Prediction r = p.predict(quadratic_curves(1.0), 200.0, level, rate, weight);
  const double fast = crossing_h(10.0, 2.0, 200.0, 24.0) - 200.0;
  const double slow = crossing_h(10.0, 1.0, 200.0, 24.0) - 200.0;
  const double tol = PredictorOptions{}.resolution_h;
  EXPECT_NEAR(r.rul_h.p05, fast, tol);  // 10 % fail early: the 5 % point is the fast group
  EXPECT_NEAR(r.rul_h.p50, slow, tol);  // unweighted, the median would sit at the fast group's time
  EXPECT_NEAR(r.rul_h.p95, slow, tol);
}

TEST(Predictor, HazardZoneGivesTheLinearFailureProbabilityOfEq23) {
  // One trajectory through a hazard zone [20, 28]: P(t) = (x(t) − 20) / 8 (Eq. 23), so P = q at
  // x = 20 + 8q.
  const Predictor p(PredictorOptions{}, HazardZone{20.0, 28.0});
  const Eigen::ArrayXd level = Eigen::ArrayXd::Constant(kN, 10.0);
  const Eigen::ArrayXd rate = Eigen::ArrayXd::Ones(kN);
  const Eigen::ArrayXd weight = Eigen::ArrayXd::Constant(kN, 1.0 / kN);
  const Prediction r = p.predict(quadratic_curves(1.0), 200.0, level, rate, weight);
  const double tol = PredictorOptions{}.resolution_h;
  EXPECT_NEAR(r.rul_h.p05, crossing_h(10.0, 1.0, 200.0, 20.0 + 8.0 * 0.05) - 200.0, tol);
  EXPECT_NEAR(r.rul_h.p50, crossing_h(10.0, 1.0, 200.0, 24.0) - 200.0, tol);
  EXPECT_NEAR(r.rul_h.p95, crossing_h(10.0, 1.0, 200.0, 20.0 + 8.0 * 0.95) - 200.0, tol);
  EXPECT_DOUBLE_EQ((HazardZone{20.0, 28.0}).failure_probability(22.0), 0.25);
}

TEST(Predictor, FlatTrajectoriesExceedTheHorizon) {
  PredictorOptions opt;
  opt.horizon_h = 500.0;
  const Predictor p(opt, HazardZone{24.0, 24.0});
  const Eigen::ArrayXd level = Eigen::ArrayXd::Constant(kN, 10.0);
  const Prediction r = p.predict(quadratic_curves(0.0), 200.0, level, Eigen::ArrayXd::Ones(kN),
                                 Eigen::ArrayXd::Constant(kN, 1.0 / kN));
  EXPECT_EQ(r.status, PredictionStatus::kHorizonExceeded);
  EXPECT_EQ(r.rul_h.p05, 500.0);
  EXPECT_EQ(r.rul_h.p95, 500.0);
  EXPECT_EQ(r.steps, static_cast<int>(std::ceil(500.0 / opt.step_h)));
}

TEST(Predictor, AlreadyFailedStateGivesZeroRul) {
  const Predictor p(PredictorOptions{}, HazardZone{24.0, 24.0});
  const Prediction r = p.predict(quadratic_curves(1.0), 200.0, Eigen::ArrayXd::Constant(kN, 25.0),
                                 Eigen::ArrayXd::Ones(kN), Eigen::ArrayXd::Constant(kN, 1.0 / kN));
  EXPECT_EQ(r.status, PredictionStatus::kOk);
  EXPECT_EQ(r.rul_h.p05, 0.0);
  EXPECT_EQ(r.rul_h.p95, 0.0);
  EXPECT_DOUBLE_EQ(r.failure_probability_now, 1.0);
}

}  // namespace
}  // namespace phm::prognostics
