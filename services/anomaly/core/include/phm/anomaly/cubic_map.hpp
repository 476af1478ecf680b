// cubic_map.hpp: the measurement map of paper §5.3 Eq. 19, feature = a w_f^3 + b w_f^2 + c w_f + d, where
// w_f = 1 - W_f is the healthy-winding ratio of the faulted phase. The coefficients are fitted offline by
// least squares on plant-model points (W_f swept 0..0.7 under the §4.1 variations).
#pragma once

#include <vector>

#include "phm/anomaly/result.hpp"

namespace phm::anomaly {

struct CubicMap {
  double a = 0.0;
  double b = 0.0;
  double c = -30.0;  // placeholder until fitted on plant data: 6 A healthy, 24 A at W_f = 0.6 (paper §6.1)
  double d = 36.0;

  double operator()(double w_f) const { return ((a * w_f + b) * w_f + c) * w_f + d; }  // Eq. 19
  double derivative(double w_f) const { return (3.0 * a * w_f + 2.0 * b) * w_f + c; }
  bool operator==(const CubicMap&) const = default;
};

// Least-squares fit of Eq. 19 to points (w_f[k], feature[k]). Fails with a reason when the sizes differ,
// a value is not finite, or fewer than 4 distinct w_f make the cubic unidentifiable.
Result<CubicMap> fit_cubic_map(std::vector<double> w_f, std::vector<double> feature);

// True when the map is strictly monotone over w_f in [w_lo, w_hi]: a feature value then names one fault
// ratio, which the particle filter's fault-ratio estimate relies on.
bool is_strictly_monotone(const CubicMap& map, double w_lo, double w_hi);

}  // namespace phm::anomaly
