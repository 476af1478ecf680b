// Standard normal variates from a 64-bit uniform source, two methods with the same distribution:
//
//  - Box-Muller (the reference, unchanged since the first plant): two 53-bit uniforms u1 in (0, 1],
//    u2 in [0, 1) give r = sqrt(-2 ln u1) and the pair (r cos 2 pi u2, r sin 2 pi u2);
//  - the ziggurat of Marsaglia and Tsang (J. Stat. Softw. 5(8), 2000) in Doornik's form
//    ("An improved ziggurat method to generate normal random samples", 2005, ZIGNOR): 128 layers
//    of equal area V under the half density e^{-x^2/2}, R = 3.442619855899 the start of the tail.
//    One 64-bit draw gives the layer i (its low 7 bits) and an independent 53-bit u in [-1, 1)
//    (its high 53 bits, Doornik's fix of the layer/value correlation of the original). The
//    candidate x = u X_i is accepted at once when |u| < X_{i+1} / X_i (98.8 % of draws); layer 0
//    falls to Marsaglia's tail method (x = -ln(U1)/R, y = -ln U2, accept when 2y > x^2), the other
//    layers to the wedge test f(X_{i+1}) + U (f(X_i) - f(X_{i+1})) < f(x) with f = e^{-x^2/2}.
//    Exact (a rejection method: the output's distribution is N(0, 1) up to the 53-bit uniforms);
//    about one 64-bit draw and no transcendental function per variate.
// The tests (normal_variate_test.cpp) check moments and the Kolmogorov-Smirnov and Anderson-
// Darling statistics on 10^6 draws of each method, and the two against each other.
#pragma once

#include <cstdint>
#include <random>

namespace phm::plant {

enum class NormalMethod { kBoxMuller, kZiggurat };

class NormalVariate {
 public:
  NormalVariate(std::uint64_t seed, NormalMethod method) : rng_(seed), method_(method) {}
  double next() { return method_ == NormalMethod::kZiggurat ? ziggurat() : box_muller(); }
  NormalMethod method() const { return method_; }

 private:
  double box_muller();
  double ziggurat();
  double uniform_open0() { return (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53; }  // (0, 1]

  std::mt19937_64 rng_;
  NormalMethod method_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace phm::plant
