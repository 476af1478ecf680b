// Synthetic feature series drawn from paper Eq. 24 with known parameters and seeded noise, and the exact end
// of life of the noise-free curve (the ground truth of the prognostics tests).
#pragma once

#include "phm/prognostics/prognoser.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace phm::prognostics::test {

struct TrueCurve {
  // Eq. 24 in hours since t = 0: f(t) = a + b t² + c e^{d t}.
  double a = 5.0;
  double b = 2e-5;
  double c = 0.2;
  double d = 0.008;
  [[nodiscard]] double operator()(double t_h) const { return a + b * t_h * t_h + c * std::exp(d * t_h); }
  // Time at which the curve reaches `threshold` (monotone: bisection to 1e-9 h).
  [[nodiscard]] double time_to(double threshold) const {
    double lo = 0.0;
    double hi = 1.0;
    while ((*this)(hi) < threshold) hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-9; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((*this)(mid) < threshold ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

enum class Noise { kGaussian, kStudentT3 };

// Samples every dt_h hours on [0, t_end_h] (two pre/post-flight checks per 1.5 h flight: dt_h = 0.75).
inline std::vector<FeatureSample> make_series(const TrueCurve& curve, std::uint64_t seed, double noise_std,
                                              double t_end_h, double dt_h = 0.75, Noise noise = Noise::kGaussian) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::student_t_distribution<double> student(3.0);
  std::vector<FeatureSample> out;
  for (int k = 0;; ++k) {
    const double t = dt_h * k;
    if (t > t_end_h) break;
    // Student-t(3) scaled to the same standard deviation (variance of t3 is 3).
    const double e = noise == Noise::kGaussian ? gauss(rng) : student(rng) / std::sqrt(3.0);
    out.push_back(FeatureSample{t, curve(t) + noise_std * e});
  }
  return out;
}

}  // namespace phm::prognostics::test
