// feature_analysis_test.cpp: the study's metrics and selection rule on hand-made points (no plant runs).
#include "feature_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace phm::feature_analysis {
namespace {

std::size_t idx(std::string_view name) { return *feature_index(name); }

// Two replicates per level at W_f = 0, 0.1, ..., 0.6: f1 = 6 + 10 W + e, e = +-0.5 alternating;
// f2 = W^2 exactly (+ 0.01); fv NaN in every run.
std::vector<GridPoint> hand_points() {
  std::vector<GridPoint> pts;
  for (int l = 0; l <= 6; ++l) {
    for (int k = 0; k < 2; ++k) {
      GridPoint p;
      p.wf = 0.1 * l;
      p.ok = true;
      p.values.fill(1.0 + p.wf);
      p.values[idx("f1")] = 6.0 + 10.0 * p.wf + (k == 0 ? 0.5 : -0.5);
      p.values[idx("f2")] = 0.01 + p.wf * p.wf;
      p.values[idx("fv")] = std::nan("");
      pts.push_back(p);
    }
  }
  return pts;
}

TEST(FeatureAnalysis, PearsonAndCubicFitMatchHandValues) {
  EXPECT_NEAR(pearson({1, 2, 3}, {2, 4, 6}), 1.0, 1e-12);
  EXPECT_NEAR(pearson({1, 2, 3}, {3, 2, 1}), -1.0, 1e-12);
  EXPECT_TRUE(std::isnan(pearson({1, 1, 1}, {1, 2, 3})));
  const std::vector<double> x{0, 0.1, 0.2, 0.3, 0.5, 0.7};
  std::vector<double> y;
  for (double w : x) y.push_back(1 - 2 * w + 3 * w * w - 4 * w * w * w);
  const auto c = fit_cubic(x, y);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->c[0], 1, 1e-9);
  EXPECT_NEAR(c->c[1], -2, 1e-9);
  EXPECT_NEAR(c->c[2], 3, 1e-8);
  EXPECT_NEAR(c->c[3], -4, 1e-8);
  EXPECT_FALSE(fit_cubic({0, 0.1, 0.2}, {1, 2, 3}));
}

TEST(FeatureAnalysis, MetricsFollowTheirDefinitions) {
  const std::vector<FeatureMetrics> m = evaluate(hand_points());
  const FeatureMetrics& f1 = m[idx("f1")];
  ASSERT_TRUE(f1.computable);
  // Healthy values 6.5 and 5.5: mean 6, sample std sqrt(0.5); at 0.1 the mean is 7.
  EXPECT_NEAR(f1.healthy_mean, 6.0, 1e-12);
  EXPECT_NEAR(f1.healthy_std, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(f1.sensitivity, 1.0 / std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(f1.mean_at_06, 12.0, 1e-12);
  EXPECT_NEAR(f1.ratio_06, 2.0, 1e-12);
  EXPECT_FALSE(f1.at_01_from_fit);
  // The cubic is the line 6 + 10 W; every residual is 0.5: precision = mean 0.5 / (6 + 10 W).
  double want = 0.0;
  for (int l = 0; l <= 6; ++l) want += 2 * 0.5 / (6.0 + l);
  EXPECT_NEAR(f1.precision, want / 14.0, 1e-9);
  // Pearson by hand: cov(W, f) = 10 var(W); var(f) = 100 var(W) + 0.25 (population forms).
  const double var_w = 0.04;  // W uniform on 0..0.6 in steps of 0.1, each twice
  EXPECT_NEAR(f1.accuracy, 10 * var_w / std::sqrt(var_w * (100 * var_w + 0.25)), 1e-9);
  // f2 is an exact quadratic: zero interpolation error, and no healthy spread (infinite sensitivity).
  EXPECT_NEAR(m[idx("f2")].precision, 0.0, 1e-9);
  EXPECT_FALSE(m[idx("fv")].computable);
  EXPECT_EQ(m[idx("fv")].nan_runs, 14u);
}

TEST(FeatureAnalysis, SelectionTakesTheMostSensitiveAccurateFeatureElseTheMostAccurate) {
  auto make = [](std::string name, double accuracy, double sensitivity) {
    FeatureMetrics f;
    f.name = std::move(name);
    f.computable = true;
    f.accuracy = accuracy;
    f.sensitivity = sensitivity;
    return f;
  };
  std::vector<FeatureMetrics> m{make("f1", 0.95, 2.0), make("fv", 0.92, 9.0), make("i_neg", 0.85, 50.0)};
  EXPECT_EQ(select_feature(m, 0.9, false).feature, "fv");
  EXPECT_EQ(select_feature(m, 0.9, true).feature, "f1");  // fv needs voltage sensors
  m[0].accuracy = 0.5;
  EXPECT_EQ(select_feature(m, 0.9, true).feature, "i_neg");  // none accurate enough: most accurate
  m[1].computable = false;
  EXPECT_EQ(select_feature(m, 0.9, false).feature, "i_neg");
}

TEST(FeatureAnalysis, Eq19MapIsFittedOverTheHealthyWindingRatio) {
  // f1 = 6 + 10 W_f = 16 - 10 w_f: the map in w_f has c = -10, d = 16 (the residuals cancel per level).
  const auto map = fit_eq19_map(hand_points(), "f1");
  ASSERT_TRUE(map);
  EXPECT_NEAR(map.value->c, -10.0, 1e-8);
  EXPECT_NEAR(map.value->d, 16.0, 1e-8);
  EXPECT_NEAR((*map.value)(1.0), 6.0, 1e-9);
  EXPECT_FALSE(fit_eq19_map(hand_points(), "fv"));  // no finite point
}

TEST(FeatureAnalysis, DerivedSeedsAreDeterministicAndDistinct) {
  EXPECT_EQ(derive_seed(1, 5), derive_seed(1, 5));
  EXPECT_NE(derive_seed(1, 5), derive_seed(1, 6));
  EXPECT_NE(derive_seed(1, 5), derive_seed(2, 5));
}

}  // namespace
}  // namespace phm::feature_analysis
