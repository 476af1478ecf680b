// signals.hpp: synthetic three-phase windows with analytically known features, for the tests.
#pragma once

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "phm/feature/window.hpp"

namespace phm::feature::test {

// x_p[k] = Re(P e^{j(w t - p 2pi/3)}) + Re(N e^{j(w t + p 2pi/3)}) + offset_p: a positive-sequence set of
// phasor P plus a negative-sequence set of phasor N (both peak amplitude), t = k / fs.
struct ThreePhase {
  std::vector<float> a, b, c;
};

inline ThreePhase sequence_set(std::size_t n, double fs_hz, double f_hz, std::complex<double> pos,
                               std::complex<double> neg, double offset = 0.0) {
  ThreePhase s;
  std::vector<float>* ph[3] = {&s.a, &s.b, &s.c};
  const double two_pi = 2.0 * std::numbers::pi;
  for (int p = 0; p < 3; ++p) {
    ph[p]->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double th = two_pi * f_hz * static_cast<double>(k) / fs_hz;
      const double shift = two_pi * p / 3.0;
      const double v = (pos * std::polar(1.0, th - shift)).real() + (neg * std::polar(1.0, th + shift)).real() + offset;
      (*ph[p])[k] = static_cast<float>(v);
    }
  }
  return s;
}

// Phase amplitudes (amp_a, amp_b, amp_c) of an otherwise balanced a-b-c set.
inline ThreePhase unbalanced(std::size_t n, double fs_hz, double f_hz, double amp_a, double amp_b, double amp_c) {
  ThreePhase s;
  const double amps[3] = {amp_a, amp_b, amp_c};
  std::vector<float>* ph[3] = {&s.a, &s.b, &s.c};
  const double two_pi = 2.0 * std::numbers::pi;
  for (int p = 0; p < 3; ++p) {
    ph[p]->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double th = two_pi * f_hz * static_cast<double>(k) / fs_hz;
      (*ph[p])[k] = static_cast<float>(amps[p] * std::cos(th - two_pi * p / 3.0));
    }
  }
  return s;
}

inline WindowView view_of(const ThreePhase& i, double fs_hz, std::string_view id = "ema_left") {
  WindowView w;
  w.actuator_id = id;
  w.test_id = 1;
  w.flight_hours = 10.0;
  w.sample_rate_hz = fs_hz;
  w.i_a = i.a;
  w.i_b = i.b;
  w.i_c = i.c;
  return w;
}

}  // namespace phm::feature::test
