// symmetrical_components.cpp: least-squares fundamental phasors and Fortescue sequence components.
// See symmetrical_components.hpp for the method and docs/services/feature.md for why.
#include "phm/feature/symmetrical_components.hpp"

#include "lanes.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

namespace phm::feature {

namespace {

using Cplx = std::complex<double>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
enum : Eigen::Index { kCos = 0, kSin = 1, kOffset = 2 };

// The O(n) reductions are compiled for AVX2 and for the x86-64 baseline, chosen at load time, as
// project0/project2 below: the same arithmetic per lane either way (lanes.hpp). The three phases are
// summed in one pass (lanes::sum3: each phase's sum is the one of a pass of its own).
PHM_FEATURE_CLONES std::array<double, 3> channel_sums(std::span<const float> a, std::span<const float> b,
                                                      std::span<const float> c) {
  return lanes::sum3(a, b, c);
}

// Normal equations of the model x[k] = A cos(w t) + B sin(w t) + C with the centred index
// t = k - (n - 1) / 2 (centring keeps the offset column nearly orthogonal to the sine column).
struct NormalEquations {
  Mat3 gram = Mat3::Zero();
  std::array<Vec3, 3> rhs{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};

NormalEquations normal_equations(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                                 double omega) {
  NormalEquations ne;
  const std::size_t n = a.size();
  const double centre = 0.5 * static_cast<double>(n - 1);
  double gcc = 0, gcs = 0, gc1 = 0, gss = 0, gs1 = 0;
  // cos/sin of omega t by rotation, z_{k+1} = z_k e^{j omega}, re-seeded exactly every kReseed samples
  // so that the rounding drift stays near 1e-14: a libm sincos per sample was half of the service's
  // time per window (bench/pipeline, docs/history/performance-pipeline.md).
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
double explained_energy(std::span<const float> a, std::span<const float> b, std::span<const float> c, double omega) {
  const NormalEquations ne = normal_equations(a, b, c, omega);
  const Eigen::LDLT<Mat3> ldlt(ne.gram);
  double e = 0.0;
  for (const Vec3& r : ne.rhs) {
    const Vec3 coef = ldlt.solve(r);
    e += r.dot(coef);
  }
  return std::isfinite(e) ? e : 0.0;
}

// The Clarke components of the phases without their means removed,
//   alpha0[k] = 2/3 (a[k] - (b[k] + c[k]) / 2),  beta0[k] = (b[k] - c[k]) / sqrt 3,
// stored for the two lag passes below, and in the same pass the sums of the three phases (lanes::sum3's
// lanes and order). The space vector of the mean-removed phases is then alpha0 - m_alpha, beta0 -
// m_beta, the same arithmetic, in the same order, as computing it from the phases in every pass.
constexpr double kAlpha = 2.0 / 3.0;
constexpr double kBeta = 1.0 / std::numbers::sqrt3;

inline __attribute__((always_inline)) std::array<double, 3> clarke_and_sums_impl(std::span<const float> a,
                                                                                 std::span<const float> b,
                                                                                 std::span<const float> c,
                                                                                 double* alpha0, double* beta0) {
  using lanes::load4;
  using lanes::v4d;
  const std::size_t n = a.size();
  v4d s0 = {}, s1 = {}, s2 = {};
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const v4d va = load4(&a[k]), vb = load4(&b[k]), vc = load4(&c[k]);
    s0 += va;
    s1 += vb;
    s2 += vc;
    const v4d al = kAlpha * (va - 0.5 * (vb + vc)), be = kBeta * (vb - vc);
    std::memcpy(alpha0 + k, &al, sizeof al);
    std::memcpy(beta0 + k, &be, sizeof be);
  }
  double t0 = 0.0, t1 = 0.0, t2 = 0.0;
  for (; k < n; ++k) {
    const double va = a[k], vb = b[k], vc = c[k];
    t0 += va;
    t1 += vb;
    t2 += vc;
    alpha0[k] = kAlpha * (va - 0.5 * (vb + vc));
    beta0[k] = kBeta * (vb - vc);
  }
  s0[0] += t0;
  s1[0] += t1;
  s2[0] += t2;
  return {lanes::total(s0), lanes::total(s1), lanes::total(s2)};
}

// Cloned as space_vector_lag below: the vector code is in the inlined body.
PHM_FEATURE_CLONES std::array<double, 3> clarke_and_sums(std::span<const float> a, std::span<const float> b,
                                                         std::span<const float> c, double* alpha0, double* beta0) {
  return clarke_and_sums_impl(a, b, c, alpha0, beta0);
}

// Lag-L autocorrelation of the Clarke space vector of the mean-removed phases:
// sum_k s[k + L] conj(s[k]), and the energy sum_k |s[k]|^2 of its first n - L samples (four lanes).
inline __attribute__((always_inline)) Cplx space_vector_lag_impl(const double* alpha0, const double* beta0,
                                                                 std::size_t n, const double means[3], std::size_t lag,
                                                                 double* energy) {
  using lanes::load4;
  using lanes::v4d;
  const double m_alpha = kAlpha * (means[0] - 0.5 * (means[1] + means[2]));
  const double m_beta = kBeta * (means[1] - means[2]);
  v4d re = {}, im = {}, e = {};
  const std::size_t m = n - lag;
  std::size_t k = 0;
  for (; k + 4 <= m; k += 4) {
    const v4d a0 = load4(alpha0 + k) - m_alpha, b0 = load4(beta0 + k) - m_beta;
    const v4d a1 = load4(alpha0 + k + lag) - m_alpha, b1 = load4(beta0 + k + lag) - m_beta;
    re += a1 * a0 + b1 * b0;
    im += b1 * a0 - a1 * b0;
    e += a0 * a0 + b0 * b0;
  }
  for (; k < m; ++k) {
    const double a0 = alpha0[k] - m_alpha, b0 = beta0[k] - m_beta;
    const double a1 = alpha0[k + lag] - m_alpha, b1 = beta0[k + lag] - m_beta;
    re[0] += a1 * a0 + b1 * b0;
    im[0] += b1 * a0 - a1 * b0;
    e[0] += a0 * a0 + b0 * b0;
  }
  if (energy != nullptr) *energy = lanes::total(e);
  return Cplx(lanes::total(re), lanes::total(im));
}

// Compiled for AVX2 and for the x86-64 baseline (the vector code is in the inlined body: a function
// with the AVX2 target may not pass or return v4d to one without it).
PHM_FEATURE_CLONES Cplx space_vector_lag(const double* alpha0, const double* beta0, std::size_t n,
                                         const double means[3], std::size_t lag, double* energy) {
  return space_vector_lag_impl(alpha0, beta0, n, means, lag, energy);
}

// Projections of channels x_p on t^m e^{j w t}, m = 0 .. order, t = k - (n - 1) / 2:
//   y[p][m] = sum_k x_p[k] t^m e^{j w t}.
// e^{j w t} is a table of e^{j w i} (i = 0 .. kBlock - 1, exact sin/cos) times the value at the
// block's start (exact sin/cos every kReseed blocks, a rotation by e^{j w kBlock} in between), so
// every sample's cos/sin is within a few ulp, and the loops carry no dependency from sample to sample
// (four lanes, lanes.hpp). t is a half-integer or integer below 2^52, exact in double.
constexpr std::size_t kBlock = 64;
constexpr std::size_t kReseed = 8;
constexpr int kMaxOrder = 2;
using Moments = std::array<std::array<Cplx, kMaxOrder + 1>, 3>;
using lanes::v4d;

template <int kOrder>
inline __attribute__((always_inline)) void project_impl(const std::span<const float>* x, int channels, double omega,
                                                        Moments& y) {
  const std::size_t n = x[0].size();
  const double centre = 0.5 * static_cast<double>(n - 1);
  alignas(64) double tc[kBlock], ts[kBlock], bc[kBlock], bs[kBlock];
  for (std::size_t i = 0; i < kBlock; ++i) {
    tc[i] = std::cos(omega * static_cast<double>(i));
    ts[i] = std::sin(omega * static_cast<double>(i));
  }
  const double rc = std::cos(omega * static_cast<double>(kBlock)), rs = std::sin(omega * static_cast<double>(kBlock));
  constexpr int kSums = 2 * (kOrder + 1);  // re, im of every order
  v4d acc[3][kSums] = {};
  double c0 = 0.0, s0 = 0.0;
  for (std::size_t k0 = 0, blk = 0; k0 < n; k0 += kBlock, ++blk) {
    const std::size_t len = std::min(kBlock, n - k0);
    const double t0 = static_cast<double>(k0) - centre;
    if (blk % kReseed == 0) {
      c0 = std::cos(omega * t0);
      s0 = std::sin(omega * t0);
    } else {
      const double c = c0;
      c0 = c * rc - s0 * rs;
      s0 = s0 * rc + c * rs;
    }
    for (std::size_t i = 0; i < kBlock; ++i) {
      bc[i] = c0 * tc[i] - s0 * ts[i];
      bs[i] = s0 * tc[i] + c0 * ts[i];
    }
    const std::size_t len4 = len & ~std::size_t{3};
    for (int p = 0; p < channels; ++p) {
      const float* xp = x[p].data() + k0;
      v4d a[kSums] = {};
      v4d t = {t0, t0 + 1.0, t0 + 2.0, t0 + 3.0};
      for (std::size_t i = 0; i < len4; i += 4) {
        const v4d v = lanes::load4(xp + i);
        const v4d xc = v * lanes::load4(bc + i), xs = v * lanes::load4(bs + i);
        a[0] += xc;
        a[1] += xs;
        if constexpr (kOrder >= 1) {
          const v4d xct = xc * t, xst = xs * t;
          a[2] += xct;
          a[3] += xst;
          if constexpr (kOrder >= 2) {
            a[4] += xct * t;
            a[5] += xst * t;
          }
        }
        t += 4.0;
      }
      for (std::size_t i = len4; i < len; ++i) {
        const double v = static_cast<double>(xp[i]), ti = t0 + static_cast<double>(i);
        const double xc = v * bc[i], xs = v * bs[i];
        a[0][0] += xc;
        a[1][0] += xs;
        if constexpr (kOrder >= 1) {
          a[2][0] += xc * ti;
          a[3][0] += xs * ti;
          if constexpr (kOrder >= 2) {
            a[4][0] += xc * ti * ti;
            a[5][0] += xs * ti * ti;
          }
        }
      }
      for (int m = 0; m < kSums; ++m) acc[p][m] += a[m];
    }
  }
  for (int p = 0; p < channels; ++p) {
    for (int m = 0; m <= kOrder; ++m) y[p][m] = Cplx(lanes::total(acc[p][2 * m]), lanes::total(acc[p][2 * m + 1]));
  }
}

// Compiled for AVX2 and for the x86-64 baseline, chosen at load time; the same arithmetic per lane.
PHM_FEATURE_CLONES void project0(const std::span<const float>* x, int channels, double omega, Moments& y) {
  project_impl<0>(x, channels, omega, y);
}
PHM_FEATURE_CLONES void project2(const std::span<const float>* x, int channels, double omega, Moments& y) {
  project_impl<2>(x, channels, omega, y);
}

// D(x) = sum_t cos(x t) over the centred index = sin(n x / 2) / sin(x / 2) (Dirichlet kernel), and
// its first two derivatives in x. Valid for 0 < x < 2 pi.
struct Dirichlet {
  double d, d1, d2;
};
Dirichlet dirichlet(double n, double x) {
  const double a = 0.5 * n, b = 0.5;
  const double g = std::sin(a * x), h = std::sin(b * x), hc = std::cos(b * x);
  const double f = g / h;
  const double f1 = (a * std::cos(a * x) - f * b * hc) / h;
  const double f2 = (-a * a * g + f * b * b * h - 2.0 * f1 * b * hc) / h;
  return {f, f1, f2};
}

// The explained energy E(w) = sum_p b_p' G^-1 b_p of the model x = A cos(w t) + B sin(w t) + C and
// its first two derivatives in w. With the centred index the Gram matrix is, in closed form,
//   G = [[n/2 + D(2w)/2, 0, D(w)], [0, n/2 - D(2w)/2, 0], [D(w), 0, n]],
// so only the projections b_p = (sum x cos, sum x sin, sum x) depend on the data; their derivatives
// are the t- and t^2-weighted projections of `project`.
struct EnergyDerivatives {
  double e = 0.0, e1 = 0.0, e2 = 0.0;
};
EnergyDerivatives energy_derivatives(const Moments& y, const double sums[3], double n, double omega) {
  const Dirichlet d1 = dirichlet(n, omega);
  const Dirichlet d2 = dirichlet(n, 2.0 * omega);
  // Gram entries and their derivatives in omega.
  const double cc = 0.5 * n + 0.5 * d2.d, cc1 = d2.d1, cc2 = 2.0 * d2.d2;
  const double ss = 0.5 * n - 0.5 * d2.d, ss1 = -d2.d1, ss2 = -2.0 * d2.d2;
  const double s = d1.d, s1 = d1.d1, s2 = d1.d2;
  const double det = cc * n - s * s, det1 = cc1 * n - 2.0 * s * s1, det2 = cc2 * n - 2.0 * (s1 * s1 + s * s2);
  EnergyDerivatives out;
  for (int p = 0; p < 3; ++p) {
    const double u = y[p][0].real(), v = y[p][0].imag();
    const double u1 = -y[p][1].imag(), v1 = y[p][1].real();
    const double u2 = -y[p][2].real(), v2 = -y[p][2].imag();
    const double w = sums[p];
    // Sine column, decoupled: v^2 / ss.
    out.e += v * v / ss;
    out.e1 += 2.0 * v * v1 / ss - v * v * ss1 / (ss * ss);
    out.e2 += 2.0 * (v1 * v1 + v * v2) / ss - 4.0 * v * v1 * ss1 / (ss * ss) -
              v * v * (ss2 / (ss * ss) - 2.0 * ss1 * ss1 / (ss * ss * ss));
    // Cosine and offset columns: (n u^2 - 2 s u w + cc w^2) / det.
    const double num = n * u * u - 2.0 * s * u * w + cc * w * w;
    const double num1 = 2.0 * n * u * u1 - 2.0 * s1 * u * w - 2.0 * s * u1 * w + cc1 * w * w;
    const double num2 = 2.0 * n * (u1 * u1 + u * u2) - 2.0 * s2 * u * w - 4.0 * s1 * u1 * w - 2.0 * s * u2 * w +
                        cc2 * w * w;
    out.e += num / det;
    out.e1 += num1 / det - num * det1 / (det * det);
    out.e2 += num2 / det - 2.0 * num1 * det1 / (det * det) - num * det2 / (det * det) +
              2.0 * num * det1 * det1 / (det * det * det);
  }
  return out;
}

// Least-squares phasors X = A - jB (peak amplitude) from the projections at omega, with the same
// closed-form Gram matrix.
std::array<Cplx, 3> phasors_from(const Moments& y, const double sums[3], double n, double omega) {
  const double dw = dirichlet(n, omega).d, d2w = dirichlet(n, 2.0 * omega).d;
  const double cc = 0.5 * n + 0.5 * d2w, ss = 0.5 * n - 0.5 * d2w, s = dw;
  const double det = cc * n - s * s;
  std::array<Cplx, 3> out;
  for (int p = 0; p < 3; ++p) {
    const double u = y[p][0].real(), v = y[p][0].imag(), w = sums[p];
    const double coef_cos = (n * u - s * w) / det;
    const double coef_sin = v / ss;
    out[p] = Cplx(coef_cos, -coef_sin);
  }
  return out;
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
      v = w;
      fv = fw;
      w = x;
      fw = fx;
      x = u;
      fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w;
        fv = fw;
        w = u;
        fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u;
        fv = fu;
      }
    }
  }
  return x;
}

}  // namespace

namespace {

// Steps 1 and the interval of step 2, shared by both refinements. Returns false when `fit` is final.
// Samples per phase up to which a thread keeps its Clarke scratch (2 x 8 bytes a sample) for the next
// window: 0.5 s at up to 16 kHz; the plant's windows have 5000.
constexpr std::size_t kKeptScratch = 8192;

struct Coarse {
  double means[3];
  double w;
  double lo, hi, bin;
};
bool coarse_frequency(std::span<const float> a, std::span<const float> b, std::span<const float> c, double min_cycles,
                      FundamentalFit& fit, Coarse& out) {
  const std::size_t n = a.size();
  assert(b.size() == n && c.size() == n && n >= 4);
  // The Clarke components, kept for the next window of this thread up to kKeptScratch samples; a
  // longer window's (up to max_samples) are freed on return.
  thread_local std::vector<double> scratch;
  scratch.resize(2 * n);
  struct Release {
    std::size_t n;
    ~Release() {
      if (n > kKeptScratch) std::vector<double>().swap(scratch);
    }
  } release{n};
  double* alpha0 = scratch.data();
  double* beta0 = scratch.data() + n;
  const std::array<double, 3> sums = clarke_and_sums(a, b, c, alpha0, beta0);
  for (int p = 0; p < 3; ++p) out.means[p] = sums[p] / static_cast<double>(n);
  double energy = 0.0;
  const Cplx r1 = space_vector_lag(alpha0, beta0, n, out.means, 1, &energy);
  // A rotating field gives |r1| close to the energy; noise or a DC-only window gives |r1| << energy.
  if (!(energy > 0.0) || !std::isfinite(energy) || !(std::abs(r1) > 1e-3 * energy)) return false;
  double omega = std::arg(r1);
  if (omega == 0.0) return false;
  const double two_pi = 2.0 * std::numbers::pi;
  const double dn = static_cast<double>(n);
  // Second pass at about a quarter period: the phase advance is ~pi/2 (no wrap) and L times larger
  // than the noise on it, so the estimate is L times more precise at high oversampling.
  const double quarter = std::floor(0.5 * std::numbers::pi / std::abs(omega));
  const std::size_t lag = static_cast<std::size_t>(std::clamp(quarter, 1.0, std::floor(dn / 4.0)));
  if (lag > 1) {
    const Cplx rl = space_vector_lag(alpha0, beta0, n, out.means, lag, nullptr);
    if (std::abs(rl) > 0.0) omega = std::arg(rl) / static_cast<double>(lag);
  }
  fit.forward_rotation = omega > 0.0;
  out.w = std::abs(omega);
  if (out.w * dn / two_pi < 0.5 * min_cycles) {  // far below the bound: do not refine noise
    fit.status = SequenceStatus::kTooFewCycles;
    fit.omega_rad_per_sample = out.w;
    fit.cycles = out.w * dn / two_pi;
    return false;
  }
  // Step 2 searches within one DFT bin either side of the coarse estimate.
  out.bin = two_pi / dn;
  out.lo = std::max(out.w - out.bin, 0.5 * out.bin);
  out.hi = std::min(out.w + out.bin, std::numbers::pi);
  return true;
}

void finish(FundamentalFit& fit, double w, std::size_t n, double min_cycles) {
  fit.omega_rad_per_sample = w;
  fit.cycles = w * static_cast<double>(n) / (2.0 * std::numbers::pi);
  fit.status = fit.cycles >= min_cycles ? SequenceStatus::kOk : SequenceStatus::kTooFewCycles;
}

// The previous refinement (kept as the reference of the Newton refinement and as its fallback):
// maximisation of the explained energy by Brent's method (golden section safeguarded by successive
// parabolic interpolation; R. P. Brent, Algorithms for Minimization without Derivatives, 1973,
// ch. 5), about 10 evaluations of the energy, tolerance 1e-6 of a bin.
double refine_brent(std::span<const float> a, std::span<const float> b, std::span<const float> c, const Coarse& k) {
  if (!(k.lo < k.hi)) return k.w;
  return maximise_brent([&](double x) { return explained_energy(a, b, c, x); }, k.lo, k.hi, 1e-6 * k.bin);
}

// Newton's method on dE/dw = 0 with the analytic first and second derivatives of the explained
// energy (energy_derivatives), one pass over the data per iteration. Converged when the Newton step
// is below kNewtonTol of a bin; the phasors of the last pass are then the least-squares phasors at
// the returned frequency. Returns nullopt (the caller falls back to Brent) when an iterate leaves
// the search interval, E is not concave at an iterate, or it has not converged in kMaxIterations
// (a maximum on the interval's edge, where dE/dw is not 0, ends there).
constexpr double kNewtonTol = 1e-9;
constexpr int kMaxIterations = 10;
constexpr double kMaxStep = 0.25;
std::optional<std::pair<double, std::array<Cplx, 3>>> refine_newton(std::span<const float> a, std::span<const float> b,
                                                                    std::span<const float> c, const Coarse& k,
                                                                    int* passes) {
  const std::size_t n = a.size();
  const double dn = static_cast<double>(n);
  // D(2w) is singular at w = pi: leave the last two bins below Nyquist to Brent.
  if (!(k.lo < k.hi) || k.hi > std::numbers::pi - 2.0 * k.bin) return std::nullopt;
  const double sums[3] = {k.means[0] * dn, k.means[1] * dn, k.means[2] * dn};
  const std::span<const float> x[3] = {a, b, c};
  double w = std::clamp(k.w, k.lo, k.hi);
  Moments y{};
  for (int it = 0; it < kMaxIterations; ++it) {
    project2(x, 3, w, y);
    ++*passes;
    const EnergyDerivatives d = energy_derivatives(y, sums, dn, w);
    // Where E is not concave (e.g. a coarse estimate biased by a strong negative sequence, between
    // the main lobe and a side lobe) E may have more than one maximum in the interval: Brent decides,
    // as before, so that the result stays the one of the reference.
    if (!std::isfinite(d.e1) || !std::isfinite(d.e2) || !(d.e2 < 0.0)) return std::nullopt;
    const double step = -d.e1 / d.e2;
    if (std::abs(step) <= kNewtonTol * k.bin) return std::pair{w, phasors_from(y, sums, dn, w)};
    // The energy's main lobe is about a bin wide either side and not quadratic far from its peak:
    // a coarse estimate half a bin off overshoots, so a step is limited to kMaxStep of a bin.
    w += std::clamp(step, -kMaxStep * k.bin, kMaxStep * k.bin);
    if (!(w >= k.lo && w <= k.hi)) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

FundamentalFit estimate_fundamental(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                                    double min_cycles) {
  FundamentalFit fit;
  Coarse k{};
  if (!coarse_frequency(a, b, c, min_cycles, fit, k)) return fit;
  if (auto r = refine_newton(a, b, c, k, &fit.passes)) {
    finish(fit, r->first, a.size(), min_cycles);
    fit.phasors = r->second;
    fit.refinement = Refinement::kNewton;
    return fit;
  }
  finish(fit, refine_brent(a, b, c, k), a.size(), min_cycles);
  fit.phasors = fit_phasors(a, b, c, fit.omega_rad_per_sample);
  fit.refinement = Refinement::kBrent;
  return fit;
}

FundamentalFit estimate_fundamental_brent(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                                          double min_cycles) {
  FundamentalFit fit;
  Coarse k{};
  if (!coarse_frequency(a, b, c, min_cycles, fit, k)) return fit;
  finish(fit, refine_brent(a, b, c, k), a.size(), min_cycles);
  fit.phasors = fit_phasors_reference(a, b, c, fit.omega_rad_per_sample);
  fit.refinement = Refinement::kBrent;
  return fit;
}

std::array<std::complex<double>, 3> fit_phasors(std::span<const float> a, std::span<const float> b,
                                                std::span<const float> c, double omega_rad_per_sample) {
  assert(b.size() == a.size() && c.size() == a.size() && a.size() >= 4);
  const std::span<const float> x[3] = {a, b, c};
  const double dn = static_cast<double>(a.size());
  const std::array<double, 3> sums = channel_sums(a, b, c);
  Moments y{};
  project0(x, 3, omega_rad_per_sample, y);
  return phasors_from(y, sums.data(), dn, omega_rad_per_sample);
}

std::array<std::complex<double>, 3> fit_phasors_reference(std::span<const float> a, std::span<const float> b,
                                                          std::span<const float> c, double omega_rad_per_sample) {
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

SequenceComponents sequence_components(const std::array<std::complex<double>, 3>& x, bool forward_rotation) {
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
