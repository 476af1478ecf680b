// Normal variates (see normal_variate.hpp for the methods and their references).

#include "phm/plant_sim/normal_variate.hpp"

#include <array>
#include <cmath>

namespace phm::plant {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr int kLayers = 128;
constexpr double kR = 3.442619855899;       // start of the tail (Marsaglia-Tsang, 128 layers)
constexpr double kV = 9.91256303526217e-3;  // area of each layer (and of the base strip with the tail)

// X_0 = V / f(R) (the base strip's virtual width), X_1 = R, X_i from the equal-area recursion,
// X_128 = 0; ratio_i = X_{i+1} / X_i.
struct Tables {
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers> ratio{};
  Tables() {
    double f = std::exp(-0.5 * kR * kR);
    x[0] = kV / f;
    x[1] = kR;
    x[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      x[static_cast<std::size_t>(i)] = std::sqrt(-2.0 * std::log(kV / x[static_cast<std::size_t>(i - 1)] + f));
      f = std::exp(-0.5 * x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)]);
    }
    for (int i = 0; i < kLayers; ++i)
      ratio[static_cast<std::size_t>(i)] = x[static_cast<std::size_t>(i + 1)] / x[static_cast<std::size_t>(i)];
  }
};
const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

double NormalVariate::box_muller() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double u1 = uniform_open0();
  const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  have_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

double NormalVariate::ziggurat() {
  const Tables& t = tables();
  for (;;) {
    const std::uint64_t w = rng_();
    const auto i = static_cast<std::size_t>(w & (kLayers - 1));
    const double u = static_cast<double>(w >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1), 53 bits
    if (std::abs(u) < t.ratio[i]) return u * t.x[i];
    if (i == 0) {  // the tail beyond R, on the side of u's sign
      double x, y;
      do {
        x = -std::log(uniform_open0()) / kR;
        y = -std::log(uniform_open0());
      } while (2.0 * y < x * x);
      return u < 0.0 ? -(kR + x) : kR + x;
    }
    const double x = u * t.x[i];
    const double f0 = std::exp(-0.5 * (t.x[i] * t.x[i] - x * x));          // f(X_i) / f(x)
    const double f1 = std::exp(-0.5 * (t.x[i + 1] * t.x[i + 1] - x * x));  // f(X_{i+1}) / f(x)
    if (f1 + (static_cast<double>(rng_() >> 11) * 0x1.0p-53) * (f0 - f1) < 1.0) return x;
  }
}

}  // namespace phm::plant
