// SIR particle filter (Eq. 20–22): determinism from the seed, tracking, robustness of the Student-t
// likelihood, systematic resampling, and safe restoration.
#include "phm/prognostics/particle_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace phm::prognostics {
namespace {

TEST(ParticleFilter, SameSeedGivesIdenticalCloudsDifferentSeedDiffers) {
  ParticleFilterOptions opt;
  ParticleFilter a(opt);
  ParticleFilter b(opt);
  opt.seed = 43;
  ParticleFilter c(opt);
  a.initialize(10.0, 0.3);
  b.initialize(10.0, 0.3);
  c.initialize(10.0, 0.3);
  for (int k = 0; k < 50; ++k) {
    a.step(0.01, 0.75, 10.0 + 0.01 * k, 0.3);
    b.step(0.01, 0.75, 10.0 + 0.01 * k, 0.3);
    c.step(0.01, 0.75, 10.0 + 0.01 * k, 0.3);
  }
  EXPECT_TRUE((a.level() == b.level()).all());
  EXPECT_TRUE((a.weight() == b.weight()).all());
  EXPECT_EQ(a.rng_state(), b.rng_state());
  EXPECT_FALSE((a.level() == c.level()).all());
}

TEST(ParticleFilter, TracksAConstantLevelWithinTheNoise) {
  ParticleFilter f(ParticleFilterOptions{});
  f.initialize(9.0, 0.5);  // start 2σ off
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.25);
  for (int k = 0; k < 200; ++k) f.step(0.0, 0.75, 10.0 + noise(rng), 0.25);
  const StateEstimate e = f.estimate();
  EXPECT_NEAR(e.level_mean, 10.0, 0.1);
  EXPECT_LE(e.level.p05, e.level.p50);
  EXPECT_LE(e.level.p50, e.level.p95);
  EXPECT_LT(e.level.p05, 10.0 + 0.1);
  EXPECT_GT(e.level.p95, 10.0 - 0.1);
}

TEST(ParticleFilter, HeavyTailedLikelihoodLimitsTheEffectOfOneOutlier) {
  ParticleFilter f(ParticleFilterOptions{});
  f.initialize(10.0, 0.1);
  for (int k = 0; k < 50; ++k) f.step(0.0, 0.75, 10.0, 0.1);
  const double before = f.level_mean();
  f.step(0.0, 0.75, 10.0 + 20.0 * 0.1, 0.1);  // a 20σ outlier
  // Under a Gaussian likelihood the cloud would jump towards the outlier; Student-t(4) keeps it close.
  EXPECT_LT(f.level_mean() - before, 0.1);
}

TEST(ParticleFilter, GrowthNoiseSpreadIsProportionalToTheIncrement) {
  // s² = σ_x² Δt + κ² (β Δf)² / Δt with σ_x = 0 and β = 1: the cloud spreads by κ Δf / √Δt.
  ParticleFilterOptions opt;
  opt.particle_count = 20000;
  opt.level_noise_ratio = 0.0;
  opt.rate_noise_per_sqrt_h = 0.0;
  opt.initial_rate_spread = 0.0;
  opt.increment_noise_ratio = 1.3;
  for (const double inc : {0.2, 0.05}) {
    ParticleFilter f(opt);
    f.initialize(1.0, 1e-12);
    f.step(inc, 4.0, 1.0 + inc, 1e6);  // a flat likelihood: the prediction step alone
    const Eigen::ArrayXd& x = f.level();
    const double mean = x.mean();
    const double sd = std::sqrt((x - mean).square().mean());
    EXPECT_NEAR(mean, 1.0 + inc, 0.05 * inc);
    EXPECT_NEAR(sd, 1.3 * inc / 2.0, 0.03 * 1.3 * inc / 2.0) << inc;
  }
  opt.increment_noise_ratio = 0.0;
  ParticleFilter f(opt);
  f.initialize(1.0, 1e-12);
  f.step(0.2, 4.0, 1.2, 1e6);
  EXPECT_LT((f.level() - f.level().mean()).abs().maxCoeff(), 1e-9);  // κ = 0: no growth noise
}

TEST(ParticleFilter, GrowthNoiseLetsTheLevelFollowARandomGrowth) {
  // Increments of mean m = 0.03 per 1.5 h step with a coefficient of variation of 1 (a log-normal rate,
  // as Eq. 7's e^{α T_w} gives), measured with a small noise. With the model giving only the mean
  // increment, a filter without growth noise lags behind the runs of fast flights; κ = CV·√Δt follows.
  auto run = [](double kappa) {
    ParticleFilterOptions opt;
    opt.increment_noise_ratio = kappa;
    ParticleFilter f(opt);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> z(0.0, 1.0);
    const double m = 0.03, dt = 1.5, sigma_ln = std::sqrt(std::log(2.0));  // CV² = e^{σ²} − 1 = 1
    double x = 0.0, err = 0.0;
    f.initialize(0.0, 0.01);
    for (int k = 0; k < 400; ++k) {
      x += m * std::exp(sigma_ln * z(rng) - 0.5 * sigma_ln * sigma_ln);
      f.step(m, dt, x + 0.01 * z(rng), 0.01);
      if (k >= 100) err += std::abs(f.level_mean() - x) / 300.0;
    }
    return err;
  };
  const double without = run(0.0);
  const double with = run(std::sqrt(1.5));
  EXPECT_LT(with, 0.5 * without) << "without " << without << ", with " << with;
}

TEST(ParticleFilter, ResamplesOnLowEssToEqualWeights) {
  ParticleFilterOptions opt;
  opt.ess_resample_fraction = 0.5;
  ParticleFilter f(opt);
  f.initialize(10.0, 1.0);  // wide cloud, sharp measurement: ESS collapses
  const FilterStepStats s = f.step(0.0, 0.75, 10.0, 0.05);
  EXPECT_TRUE(s.resampled);
  EXPECT_LT(s.effective_sample_size, 0.5 * opt.particle_count);
  EXPECT_TRUE((f.weight() == 1.0 / opt.particle_count).all());
  EXPECT_NEAR(f.level_mean(), 10.0, 0.05);
}

TEST(ParticleFilter, DoesNotResampleWhenEssStaysHigh) {
  ParticleFilter f(ParticleFilterOptions{});
  f.initialize(10.0, 0.01);
  const FilterStepStats s = f.step(0.0, 0.75, 10.0, 1.0);  // flat likelihood over the cloud
  EXPECT_FALSE(s.resampled);
  EXPECT_GT(s.effective_sample_size, 0.99 * 500);
  EXPECT_NEAR(f.weight().sum(), 1.0, 1e-12);
}

TEST(ParticleFilter, RestoreRejectsInconsistentStateAndKeepsTheCloud) {
  ParticleFilter f(ParticleFilterOptions{});
  f.initialize(10.0, 0.3);
  const Eigen::ArrayXd level = f.level();
  const std::string rng = f.rng_state();
  Eigen::ArrayXd rate = f.rate();
  Eigen::ArrayXd weight = f.weight();
  EXPECT_FALSE(f.restore(level.head(10), rate, weight, rng));  // size
  rate(3) = -1.0;
  EXPECT_FALSE(f.restore(level, rate, weight, rng));  // negative rate
  rate(3) = 1.0;
  weight(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(f.restore(level, rate, weight, rng));  // NaN weight
  weight = f.weight();
  EXPECT_FALSE(f.restore(level, rate, weight, "not an engine"));
  EXPECT_TRUE((f.level() == level).all());
  EXPECT_EQ(f.rng_state(), rng);
  EXPECT_TRUE(f.restore(level, rate, weight, rng));
}

}  // namespace
}  // namespace phm::prognostics
