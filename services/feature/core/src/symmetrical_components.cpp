// symmetrical_components.cpp: least-squares fundamental phasors and Fortescue sequence components.
// See symmetrical_components.hpp for the method and docs/services/feature.md for why.
#include "phm/feature/symmetrical_components.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace phm::feature {

namespace {

using Cplx = std::complex<double>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
enum : Eigen::Index { kCos = 0, kSin = 1, kOffset = 2 };

double mean(std::span<const float> x) {
  double s = 0.0;
  for (float v : x) s += v;
  return s / static_cast<double>(x.size());
}

// Normal equations of the model x[k] = A cos(w t) + B sin(w t) + C with the centred index
// t = k - (n - 1) / 2 (centring keeps the offset column nearly orthogonal to the sine column).
struct NormalEquations {
  Mat3 gram = Mat3::Zero();
  std::array<Vec3, 3> rhs{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};

NormalEquations normal_equations(std::span<const float> a, std::span<const float> b,
                                 std::span<const float> c, double omega) {
  NormalEquations ne;
  const std::size_t n = a.size();
  const double centre = 0.5 * static_cast<double>(n - 1);
  double gcc = 0, gcs = 0, gc1 = 0, gss = 0, gs1 = 0;
  // cos/sin of omega t by rotation, z_{k+1} = z_k e^{j omega}, re-seeded exactly every kReseed samples
  // so that the rounding drift stays near 1e-14: a libm sincos per sample was half of the service's
  // time per window (bench/pipeline, docs/performance.md).
  constexpr std::size_t kReseed = 64;
  const double step_c = std::cos(omega), step_s = std::sin(omega);
  double co = 0.0, si = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k % kReseed == 0) {
      const double t = static_cast<double>(k) - centre;
      co = std::cos(omega * t);
      si = std::sin(omega * t);
    } else {
      const double c0 = co;
      co = c0 * step_c - si * step_s;
      si = si * step_c + c0 * step_s;
    }
    gcc += co * co;
    gcs += co * si;
    gc1 += co;
    gss += si * si;
    gs1 += si;
    const double x[3] = {a[k], b[k], c[k]};
    for (int p = 0; p < 3; ++p) {
      ne.rhs[p](kCos) += co * x[p];
      ne.rhs[p](kSin) += si * x[p];
      ne.rhs[p](kOffset) += x[p];
    }
  }
  ne.gram << gcc, gcs, gc1, gcs, gss, gs1, gc1, gs1, static_cast<double>(n);
  return ne;
}

// Energy explained by the least-squares fit, summed over the phases: sum_p b_p' G^-1 b_p.
double explained_energy(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                        double omega) {
  const NormalEquations ne = normal_equations(a, b, c, omega);
  const Eigen::LDLT<Mat3> ldlt(ne.gram);
  double e = 0.0;
  for (const Vec3& r : ne.rhs) {
    const Vec3 coef = ldlt.solve(r);
    e += r.dot(coef);
  }
  return std::isfinite(e) ? e : 0.0;
}

// Lag-L autocorrelation of the Clarke space vector of the mean-removed phases.
Cplx space_vector_lag(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                      const double means[3], std::size_t lag, double* energy) {
  const std::size_t n = a.size();
  const double k_alpha = 2.0 / 3.0;
  const double k_beta = 1.0 / std::numbers::sqrt3;
  auto sv = [&](std::size_t k) {
    const double xa = a[k] - means[0], xb = b[k] - means[1], xc = c[k] - means[2];
    return Cplx(k_alpha * (xa - 0.5 * (xb + xc)), k_beta * (xb - xc));
  };
  Cplx r(0.0, 0.0);
  double e = 0.0;
  for (std::size_t k = 0; k + lag < n; ++k) {
    const Cplx s0 = sv(k);
    r += sv(k + lag) * std::conj(s0);
    e += std::norm(s0);
  }
  if (energy != nullptr) *energy = e;
  return r;
}

// Brent's method for the maximum of f on [lo, hi] to an absolute tolerance xtol in x.
template <class F>
double maximise_brent(F&& f, double lo, double hi, double xtol) {
  const double cgold = 0.5 * (3.0 - std::sqrt(5.0));
  double x = lo + cgold * (hi - lo), v = x, w = x;
  double fx = -f(x), fv = fx, fw = fx;  // minimise -f
  double d = 0.0, e = 0.0;
  for (int it = 0; it < 100; ++it) {
    const double xm = 0.5 * (lo + hi);
    const double tol1 = xtol, tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (hi - lo)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      // Parabola through x, v, w.
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double etemp = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * etemp) && p > q * (lo - x) && p < q * (hi - x)) {
        d = p / q;
        const double u = x + d;
        if (u - lo < tol2 || hi - u < tol2) d = xm >= x ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm ? lo : hi) - x;
      d = cgold * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + (d >= 0.0 ? tol1 : -tol1);
    const double fu = -f(u);
    if (fu <= fx) {
      (u >= x ? lo : hi) = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  return x;
}

}  // namespace

FundamentalFit estimate_fundamental(std::span<const float> a, std::span<const float> b,
                                    std::span<const float> c, double min_cycles) {
  const std::size_t n = a.size();
  assert(b.size() == n && c.size() == n && n >= 4);
  FundamentalFit fit;
  const double means[3] = {mean(a), mean(b), mean(c)};
  double energy = 0.0;
  const Cplx r1 = space_vector_lag(a, b, c, means, 1, &energy);
  // A rotating field gives |r1| close to the energy; noise or a DC-only window gives |r1| << energy.
  if (!(energy > 0.0) || !std::isfinite(energy) || !(std::abs(r1) > 1e-3 * energy)) return fit;
  double omega = std::arg(r1);
  if (omega == 0.0) return fit;
  const double two_pi = 2.0 * std::numbers::pi;
  const double dn = static_cast<double>(n);
  // Second pass at about a quarter period: the phase advance is ~pi/2 (no wrap) and L times larger
  // than the noise on it, so the estimate is L times more precise at high oversampling.
  const double quarter = std::floor(0.5 * std::numbers::pi / std::abs(omega));
  const std::size_t lag = static_cast<std::size_t>(std::clamp(quarter, 1.0, std::floor(dn / 4.0)));
  if (lag > 1) {
    const Cplx rl = space_vector_lag(a, b, c, means, lag, nullptr);
    if (std::abs(rl) > 0.0) omega = std::arg(rl) / static_cast<double>(lag);
  }
  fit.forward_rotation = omega > 0.0;
  double w = std::abs(omega);
  if (w * dn / two_pi < 0.5 * min_cycles) {  // far below the bound: do not refine noise
    fit.status = SequenceStatus::kTooFewCycles;
    fit.omega_rad_per_sample = w;
    fit.cycles = w * dn / two_pi;
    return fit;
  }
  // Maximisation of the explained energy within one DFT bin either side, by Brent's method (golden
  // section safeguarded by successive parabolic interpolation; R. P. Brent, Algorithms for
  // Minimization without Derivatives, 1973, ch. 5). The energy is smooth and, near its peak, nearly
  // quadratic in omega, so the parabolic steps converge superlinearly: about 10 evaluations instead of
  // the 42 of a fixed 40-step golden section. Tolerance 1e-6 of a bin: the phase then drifts by at
  // most 2 pi 1e-6 over the window, and the amplitudes change by O(1e-12) relative.
  const double bin = two_pi / dn;
  double lo = std::max(w - bin, 0.5 * bin);
  double hi = std::min(w + bin, std::numbers::pi);
  if (lo < hi) w = maximise_brent([&](double x) { return explained_energy(a, b, c, x); }, lo, hi, 1e-6 * bin);
  fit.omega_rad_per_sample = w;
  fit.cycles = w * dn / two_pi;
  fit.status = fit.cycles >= min_cycles ? SequenceStatus::kOk : SequenceStatus::kTooFewCycles;
  return fit;
}

std::array<std::complex<double>, 3> fit_phasors(std::span<const float> a, std::span<const float> b,
                                                std::span<const float> c,
                                                double omega_rad_per_sample) {
  assert(b.size() == a.size() && c.size() == a.size() && a.size() >= 4);
  const NormalEquations ne = normal_equations(a, b, c, omega_rad_per_sample);
  const Eigen::LDLT<Mat3> ldlt(ne.gram);
  std::array<Cplx, 3> phasors;
  for (int p = 0; p < 3; ++p) {
    const Vec3 coef = ldlt.solve(ne.rhs[p]);
    // A cos + B sin = Re((A - jB) e^{j w t})
    phasors[p] = Cplx(coef(kCos), -coef(kSin));
  }
  return phasors;
}

SequenceComponents sequence_components(const std::array<std::complex<double>, 3>& x,
                                       bool forward_rotation) {
  const Cplx a = std::polar(1.0, 2.0 * std::numbers::pi / 3.0);
  const Cplx a2 = a * a;
  SequenceComponents s;
  s.zero = (x[0] + x[1] + x[2]) / 3.0;
  s.positive = (x[0] + a * x[1] + a2 * x[2]) / 3.0;
  s.negative = (x[0] + a2 * x[1] + a * x[2]) / 3.0;
  if (!forward_rotation) std::swap(s.positive, s.negative);
  return s;
}

}  // namespace phm::feature
