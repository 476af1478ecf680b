// cubic_map_test.cpp: Eq. 19 map, its least-squares fit and the monotonicity check.
#include "phm/anomaly/cubic_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "synthetic.hpp"

namespace phm::anomaly {
namespace {

TEST(CubicMap, EvaluatesEq19) {
  const CubicMap m{2.0, -3.0, 1.0, 5.0};
  EXPECT_DOUBLE_EQ(m(0.5), 2.0 * 0.125 - 3.0 * 0.25 + 0.5 + 5.0);
  EXPECT_DOUBLE_EQ(m.derivative(0.5), 6.0 * 0.25 - 6.0 * 0.5 + 1.0);
}

TEST(FitCubicMap, RecoversExactCoefficients) {
  const CubicMap truth{2.0, -3.0, 1.0, 5.0};
  std::vector<double> w, f;
  for (int k = 0; k <= 10; ++k) {
    w.push_back(0.3 + 0.07 * k);
    f.push_back(truth(w.back()));
  }
  const auto fit = fit_cubic_map(w, f);
  ASSERT_TRUE(fit.ok()) << fit.error;
  EXPECT_NEAR(fit.value->a, 2.0, 1e-9);
  EXPECT_NEAR(fit.value->b, -3.0, 1e-9);
  EXPECT_NEAR(fit.value->c, 1.0, 1e-9);
  EXPECT_NEAR(fit.value->d, 5.0, 1e-9);
}

TEST(FitCubicMap, NoisyPointsGiveTheLeastSquaresSolution) {
  // Least squares: the residual is orthogonal to every column of the Vandermonde matrix.
  test::Rng rng(5);
  std::vector<double> w, f;
  for (int k = 0; k < 200; ++k) {
    w.push_back(0.3 + 0.7 * rng.uniform());
    f.push_back(36.0 - 30.0 * w.back() + 0.5 * rng.normal());
  }
  const auto fit = fit_cubic_map(w, f);
  ASSERT_TRUE(fit.ok());
  double dot[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < w.size(); ++k) {
    const double r = f[k] - (*fit.value)(w[k]);
    dot[0] += r * w[k] * w[k] * w[k];
    dot[1] += r * w[k] * w[k];
    dot[2] += r * w[k];
    dot[3] += r;
  }
  for (double d : dot) EXPECT_NEAR(d, 0.0, 1e-8);
  EXPECT_NEAR((*fit.value)(1.0), 6.0, 0.3);
}

TEST(FitCubicMap, UnidentifiableOrBadInputIsAReason) {
  EXPECT_FALSE(fit_cubic_map({1, 2, 3}, {1, 2}).ok());
  EXPECT_FALSE(fit_cubic_map({1, 2, 3}, {1, 2, 3}).ok());
  EXPECT_FALSE(fit_cubic_map({1, 1, 2, 2, 3, 3}, {1, 1, 2, 2, 3, 3}).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto r = fit_cubic_map({0.1, 0.2, 0.3, 0.4}, {1, nan, 3, 4});
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("not finite"), std::string::npos);
}

TEST(CubicMap, MonotonicityCheck) {
  EXPECT_TRUE(is_strictly_monotone(CubicMap{}, 0.3, 1.0));                     // default, decreasing
  EXPECT_TRUE(is_strictly_monotone(CubicMap{1.0, 0.0, 0.0, 0.0}, 0.0, 1.0));   // w^3: h'(0) = 0 only
  EXPECT_FALSE(is_strictly_monotone(CubicMap{0.0, 0.0, 0.0, 6.0}, 0.0, 1.0));  // constant
  const CubicMap valley{0.0, 1.0, -1.0, 0.0};                                  // h' = 2w - 1 changes sign at 0.5
  EXPECT_FALSE(is_strictly_monotone(valley, 0.0, 1.0));
  EXPECT_TRUE(is_strictly_monotone(valley, 0.6, 1.0));
  const CubicMap wiggle{4.0, -6.0, 2.5, 0.0};  // h' = 12w^2 - 12w + 2.5, negative at the vertex 0.5
  EXPECT_FALSE(is_strictly_monotone(wiggle, 0.0, 1.0));
}

}  // namespace
}  // namespace phm::anomaly
