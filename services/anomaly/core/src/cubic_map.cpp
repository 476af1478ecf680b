// cubic_map.cpp: least-squares fit of the Eq. 19 measurement map and its monotonicity check.
#include "phm/anomaly/cubic_map.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>

namespace phm::anomaly {

Result<CubicMap> fit_cubic_map(std::vector<double> w_f, std::vector<double> feature) {
  using R = Result<CubicMap>;
  if (w_f.size() != feature.size()) return R::failure("w_f and feature differ in length");
  for (std::size_t k = 0; k < w_f.size(); ++k) {
    if (!std::isfinite(w_f[k]) || !std::isfinite(feature[k])) {
      return R::failure("point " + std::to_string(k) + " is not finite");
    }
  }
  if (std::set<double>(w_f.begin(), w_f.end()).size() < 4) {
    return R::failure("a cubic needs at least 4 distinct w_f values");
  }
  const Eigen::Index n = static_cast<Eigen::Index>(w_f.size());
  Eigen::MatrixXd vandermonde(n, 4);
  Eigen::VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = w_f[static_cast<std::size_t>(k)];
    vandermonde(k, 0) = w * w * w;
    vandermonde(k, 1) = w * w;
    vandermonde(k, 2) = w;
    vandermonde(k, 3) = 1.0;
    y(k) = feature[static_cast<std::size_t>(k)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(vandermonde);
  if (qr.rank() < 4) return R::failure("the points do not determine a cubic (rank deficient)");
  const Eigen::Vector4d coef = qr.solve(y);
  if (!coef.allFinite()) return R::failure("the fit is not finite");
  return R::success(CubicMap{coef(0), coef(1), coef(2), coef(3)});
}

bool is_strictly_monotone(const CubicMap& m, double w_lo, double w_hi) {
  if (!(w_lo < w_hi)) return false;
  // h' is a quadratic: its extremes on [w_lo, w_hi] are at the ends or at its vertex.
  double lo = std::min(m.derivative(w_lo), m.derivative(w_hi));
  double hi = std::max(m.derivative(w_lo), m.derivative(w_hi));
  if (m.a != 0.0) {
    const double vertex = -m.b / (3.0 * m.a);
    if (vertex > w_lo && vertex < w_hi) {
      lo = std::min(lo, m.derivative(vertex));
      hi = std::max(hi, m.derivative(vertex));
    }
  }
  const double rise = m(w_hi) - m(w_lo);
  return (lo >= 0.0 && rise > 0.0) || (hi <= 0.0 && rise < 0.0);
}

}  // namespace phm::anomaly
