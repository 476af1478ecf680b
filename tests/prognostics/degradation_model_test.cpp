// Eq. 24 model and its windowed fit: exact recovery on noise-free data, bounds, numerically sane time
// scaling for an old series, hour-unit conversion.
#include "phm/prognostics/degradation_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace phm::prognostics {
namespace {

struct Window {
  std::vector<double> tau;
  std::vector<double> y;
};

// Eq. 24 in scaled time, sampled every 0.75 h (T_s = 100 h) over [t0_h, t0_h + 75 h).
Window eq24_window(double a, double b, double c, double d, double t0_h, std::size_t n = 100) {
  Window w;
  for (std::size_t i = 0; i < n; ++i) {
    const double tau = (t0_h + 0.75 * static_cast<double>(i)) / 100.0;
    w.tau.push_back(tau);
    w.y.push_back(a + b * tau * tau + c * std::exp(d * tau));
  }
  return w;
}

TEST(ModelFitter, LinearSolveRecoversExactParametersAtTheTrueD) {
  // a = 5, B = 0.2 (per τ²), C = 0.2, D = 0.8 (per τ): the reference curve of the prognoser tests.
  const Window w = eq24_window(5.0, 0.2, 0.2, 0.8, 250.0);
  ModelFitter fitter(ModelFitOptions{}, 100);
  const FitResult r = fitter.solve_linear(w.tau.data(), w.y.data(), w.tau.size(), 0.8);
  const DegradationModel m(r.params, 0.0, 100.0);
  // Over a 75 h window 1, τ² and e^{Dτ} are nearly collinear; the 1e-10 ridge biases the weakest direction
  // by ~1e-6 relative, far below any feature noise.
  EXPECT_NEAR(m.a(), 5.0, 1e-5);
  EXPECT_NEAR(r.params.b, 0.2, 1e-5);
  EXPECT_NEAR(m.c(), 0.2, 1e-5);
  EXPECT_LT(r.ssr, 1e-12);
}

TEST(ModelFitter, WarmStartedFitsConvergeToTheTrueExponentRate) {
  // 100 samples 5 h apart over 500 h: long enough for D to be identifiable.
  Window w;
  for (int i = 0; i < 100; ++i) {
    const double tau = 0.05 * i;
    w.tau.push_back(tau);
    w.y.push_back(5.0 + 0.2 * tau * tau + 0.2 * std::exp(0.8 * tau));
  }
  ModelFitter fitter(ModelFitOptions{}, 100);
  FitResult r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), 0.0, true);
  for (int i = 0; i < 20; ++i) r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), r.params.d, false);
  EXPECT_NEAR(r.params.d, 0.8, 0.8 * 1e-3);
  const DegradationModel m(r.params, 0.0, 100.0);
  // The fitted curve reproduces the data (noise-free) to far below any feature noise.
  EXPECT_LT(std::sqrt(r.ssr / 100.0), 1e-4);
  EXPECT_NEAR(m.value_at_h(600.0), 5.0 + 0.2 * 36.0 + 0.2 * std::exp(4.8), 1e-3);  // 100 h beyond the data
}

TEST(ModelFitter, ShortWindowFitReproducesTheCurveEvenWhereDIsPoorlyIdentified) {
  // 75 h window: several (B, C, D) fit the curve equally well; the fit must still reproduce it.
  const Window w = eq24_window(5.0, 0.2, 0.2, 0.8, 250.0);
  ModelFitter fitter(ModelFitOptions{}, 100);
  FitResult r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), 0.0, true);
  for (int i = 0; i < 20; ++i) r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), r.params.d, false);
  EXPECT_LT(std::sqrt(r.ssr / 100.0), 1e-4);
  const DegradationModel m(r.params, 0.0, 100.0);
  EXPECT_NEAR(m.value_at_h(325.0), 5.0 + 0.2 * 3.25 * 3.25 + 0.2 * std::exp(0.8 * 3.25), 0.01);
}

TEST(ModelFitter, BoundsHoldForADecreasingSeries) {
  // A "healing" series: the bounds B ≥ 0, C ≥ 0, D in [D_min, D_max] keep the fit non-decreasing.
  Window w;
  for (int i = 0; i < 100; ++i) {
    w.tau.push_back(2.0 + 0.0075 * i);
    w.y.push_back(20.0 - 3.0 * 0.0075 * i);
  }
  ModelFitter fitter(ModelFitOptions{}, 100);
  const FitResult r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), 0.0, true);
  EXPECT_GE(r.params.b, 0.0);
  EXPECT_GE(r.params.c_ref, 0.0);
  EXPECT_GE(r.params.d, fitter.d_min());
  EXPECT_LE(r.params.d, fitter.d_max());
  const DegradationModel m(r.params, 0.0, 100.0);
  for (double t = 200.0; t < 400.0; t += 10.0) EXPECT_GE(m.value_at_h(t + 10.0), m.value_at_h(t));
}

TEST(ModelFitter, ExponentRateIsClampedToItsUpperBound) {
  // Curvature far beyond D_max (e-folding 2 h): D stops at D_max and stays finite.
  const Window w = eq24_window(1.0, 0.0, 1e-6, 50.0, 0.0, 60);
  ModelFitOptions opt;
  ModelFitter fitter(opt, 100);
  FitResult r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), 0.0, true);
  for (int i = 0; i < 5; ++i) r = fitter.fit(w.tau.data(), w.y.data(), w.tau.size(), r.params.d, false);
  EXPECT_DOUBLE_EQ(r.params.d, opt.max_exp_rate_per_h * opt.time_scale_h);
  EXPECT_TRUE(std::isfinite(r.params.a) && std::isfinite(r.params.b) && std::isfinite(r.params.c_ref));
}

TEST(ModelFitter, OldSeriesStaysNumericallySane) {
  // Window at t = 5000 h with D = 0.8/τ: e^{D τ} ≈ e^{40} in the literal Eq. 24, but the anchored
  // exponential column is ≤ 1 and the fit still reproduces the data.
  const double c = 0.2 * std::exp(-0.8 * 48.0);  // so that the exponential term is 0.2 e^{0.8(τ−48)}
  const Window w = eq24_window(5.0, 0.001, c, 0.8, 4800.0);
  ModelFitter fitter(ModelFitOptions{}, 100);
  const FitResult r = fitter.solve_linear(w.tau.data(), w.y.data(), w.tau.size(), 0.8);
  const DegradationModel m(r.params, 0.0, 100.0);
  EXPECT_LT(std::sqrt(r.ssr / 100.0), 1e-6);
  EXPECT_TRUE(std::isfinite(m.c()));
  EXPECT_NEAR(m.value_at_tau(w.tau.front()), w.y.front(), 1e-6);
  EXPECT_NEAR(m.value_at_tau(w.tau.back()), w.y.back(), 1e-6);
  EXPECT_NEAR(r.params.d, 0.8, 0.0);
}

TEST(DegradationModel, HourCoefficientsReproduceTheScaledModel) {
  ModelParameters p;
  p.a = 4.0;
  p.b = 0.3;
  p.c_ref = 0.5;
  p.d = 0.9;
  p.tau_ref = 2.5;
  const double origin_h = 120.0;
  const DegradationModel m(p, origin_h, 100.0);
  for (double t = 120.0; t < 600.0; t += 37.0) {
    const double s = t - origin_h;
    const double eq24_h = m.a() + m.b_per_h2() * s * s + m.c() * std::exp(m.d_per_h() * s);  // Eq. 24
    EXPECT_NEAR(m.value_at_h(t), eq24_h, 1e-9 * std::abs(eq24_h));
  }
}

TEST(ModelFitter, SampledCurvesRespectTheBoundsAndAreDeterministic) {
  const Window w = eq24_window(5.0, 0.2, 0.2, 0.8, 250.0);
  ModelFitter fitter(ModelFitOptions{}, 100);
  const CurveSamples a = fitter.sample_curves(w.tau.data(), w.y.data(), 100, 0.3, 0.8, 0.0, 500, 7);
  const CurveSamples b = fitter.sample_curves(w.tau.data(), w.y.data(), 100, 0.3, 0.8, 0.0, 500, 7);
  EXPECT_TRUE((a.b >= 0.0).all());
  EXPECT_TRUE((a.c_ref >= 0.0).all());
  EXPECT_NEAR(a.probability.sum(), 1.0, 1e-12);
  EXPECT_TRUE((a.b == b.b).all() && (a.c_ref == b.c_ref).all() && (a.hypothesis == b.hypothesis).all());
  EXPECT_TRUE((a.hypothesis >= 0).all() && (a.hypothesis < a.d.size()).all());
}

}  // namespace
}  // namespace phm::prognostics
