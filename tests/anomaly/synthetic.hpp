// synthetic.hpp: seeded synthetic feature series with a known fault-ratio history, for the detector
// tests and the error-rate tool, until plant-model series replace them.
//
// feature_k = map(1 - W_f,k) + offset + noise_k, map = the default Eq. 19 placeholder (6 A healthy,
// 30 A per unit of W_f), offset ~ N(0, offset_spread) per series (the §4.1 actuator-to-actuator spread),
// noise = scale * Student-t(dof) (heavy-tailed; std = scale sqrt(dof / (dof - 2)) = 1.03 A by default).
// W_f: 0 (healthy), a step at change_index, or exponential growth W_f0 e^{gamma (k - change_index)}
// (paper Eq. 7) from change_index on; optionally a seasonal swing of the healthy level. Samples are 0.75 flight hours apart (two monitored windows per
// 1.5 h flight). All random numbers come from std::mt19937_64 with explicit conversions, so a seed
// names the same series on every platform.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "phm/anomaly/cubic_map.hpp"

namespace phm::anomaly::test {

enum class FaultShape { kNone, kStep, kExponential };

struct SeriesSpec {
  std::size_t length = 400;
  FaultShape shape = FaultShape::kNone;
  std::size_t change_index = 200;
  double step_fault_ratio = 0.1;
  double initial_fault_ratio = 1e-3;  // exponential: W_f at change_index
  double growth_per_sample = 0.016;   // exponential: gamma
  double noise_scale_a = 0.8;
  int noise_dof = 5;
  double offset_spread_a = 0.5;
  double hours_per_sample = 0.75;
  // Non-stationary healthy level (seasonal ambient temperature): + A sin(2 pi k / period).
  double seasonal_amplitude_a = 0.0;
  double seasonal_period = 800.0;  // samples: about a year of flights
  CubicMap map;
};

struct Series {
  std::vector<double> feature;
  std::vector<double> fault_ratio;
  std::vector<double> flight_hours;
};

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  double student_t(int dof) {
    double chi2 = 0.0;
    for (int k = 0; k < dof; ++k) {
      const double z = normal();
      chi2 += z * z;
    }
    return normal() / std::sqrt(chi2 / dof);
  }

 private:
  std::mt19937_64 g_;
};

inline Series make_series(const SeriesSpec& s, std::uint64_t seed) {
  Rng rng(seed);
  Series out;
  const double offset = s.offset_spread_a * rng.normal();
  for (std::size_t k = 0; k < s.length; ++k) {
    double wf = 0.0;
    if (k >= s.change_index) {
      if (s.shape == FaultShape::kStep) wf = s.step_fault_ratio;
      if (s.shape == FaultShape::kExponential) {
        wf = std::min(0.7,
                      s.initial_fault_ratio * std::exp(s.growth_per_sample * static_cast<double>(k - s.change_index)));
      }
    }
    out.fault_ratio.push_back(wf);
    const double season = s.seasonal_amplitude_a *
                          std::sin(2.0 * std::numbers::pi * static_cast<double>(k) / s.seasonal_period);
    out.feature.push_back(s.map(1.0 - wf) + offset + season + s.noise_scale_a * rng.student_t(s.noise_dof));
    out.flight_hours.push_back(s.hours_per_sample * static_cast<double>(k));
  }
  return out;
}

}  // namespace phm::anomaly::test
