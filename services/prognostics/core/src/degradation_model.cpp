// Eq. 24 model and its windowed fit; see degradation_model.hpp for the equations, scaling and bounds.
#include "phm/prognostics/degradation_model.hpp"

#include "phm/prognostics/random.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace phm::prognostics {

namespace {
constexpr double kMaxExponent = 700.0;  // e^700 ≈ 1e304: finite

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;
enum : Eigen::Index { kA = 0, kB = 1, kC = 2, kD = 3 };
}  // namespace

double DegradationModel::value_at_tau(double tau) const noexcept {
  const double exponent = std::min(params_.d * (tau - params_.tau_ref), kMaxExponent);
  return params_.a + params_.b * tau * tau + params_.c_ref * std::exp(exponent);  // Eq. 24
}

double DegradationModel::c() const noexcept {
  // C = C_r e^{−D τ_r}: may underflow to 0 for an old series; it is for reporting only.
  return params_.c_ref * std::exp(std::max(-params_.d * params_.tau_ref, -kMaxExponent));
}

ModelFitter::ModelFitter(const ModelFitOptions& options, std::size_t capacity)
    : options_(options),
      d_min_(options.min_exp_rate_per_h * options.time_scale_h),
      d_max_(options.max_exp_rate_per_h * options.time_scale_h),
      exp_col_(static_cast<Eigen::Index>(capacity)),
      jd_col_(static_cast<Eigen::Index>(capacity)),
      res_col_(static_cast<Eigen::Index>(capacity)) {
  assert(capacity >= 5);
}

FitResult ModelFitter::solve_linear(const double* tau_ptr, const double* y_ptr, std::size_t n, double d) {
  assert(n >= 3 && static_cast<Eigen::Index>(n) <= exp_col_.size());
  const Eigen::Index m = static_cast<Eigen::Index>(n);
  const Eigen::Map<const Eigen::ArrayXd> tau(tau_ptr, m);
  const Eigen::Map<const Eigen::ArrayXd> y(y_ptr, m);
  const double tau_ref = tau(m - 1);
  exp_col_.head(m) = ((tau - tau_ref) * d).exp();
  const Eigen::Ref<const Eigen::ArrayXd> e = exp_col_.head(m);

  // Normal equations of y ≈ A·1 + B·τ² + C_r·e (Eq. 24 for fixed D).
  Mat3 g;
  Vec3 h;
  g(kA, kA) = static_cast<double>(n);
  g(kA, kB) = g(kB, kA) = tau.square().sum();
  g(kA, kC) = g(kC, kA) = e.sum();
  g(kB, kB) = tau.square().square().sum();
  g(kB, kC) = g(kC, kB) = (tau.square() * e).sum();
  g(kC, kC) = e.square().sum();
  h(kA) = y.sum();
  h(kB) = (tau.square() * y).sum();
  h(kC) = (e * y).sum();

  // Column equilibration: τ² reaches 10³ while 1 and e are O(1).
  Vec3 s;
  for (Eigen::Index j = 0; j < 3; ++j) s(j) = g(j, j) > 0.0 ? std::sqrt(g(j, j)) : 1.0;
  Mat3 gs = g.array() / (s * s.transpose()).array();
  gs.diagonal().array() += options_.ridge;
  const Vec3 hs = h.array() / s.array();

  // Exact QP under B ≥ 0, C_r ≥ 0: the optimum is the unconstrained minimiser on one of the four faces.
  static constexpr std::array<std::array<bool, 3>, 4> kFaces{
      {{true, true, true}, {true, false, true}, {true, true, false}, {true, false, false}}};
  Vec3 best = Vec3::Zero();
  Vec3 free_theta = Vec3::Zero();
  double best_obj = std::numeric_limits<double>::infinity();
  for (const std::array<bool, 3>& free : kFaces) {
    std::array<Eigen::Index, 3> idx{};
    Eigen::Index k = 0;
    for (Eigen::Index j = 0; j < 3; ++j)
      if (free[static_cast<std::size_t>(j)]) idx[static_cast<std::size_t>(k++)] = j;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> sub(k, k);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> rhs(k);
    for (Eigen::Index r = 0; r < k; ++r) {
      rhs(r) = hs(idx[static_cast<std::size_t>(r)]);
      for (Eigen::Index c = 0; c < k; ++c)
        sub(r, c) = gs(idx[static_cast<std::size_t>(r)], idx[static_cast<std::size_t>(c)]);
    }
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> sol = sub.ldlt().solve(rhs);
    Vec3 theta = Vec3::Zero();
    for (Eigen::Index r = 0; r < k; ++r) theta(idx[static_cast<std::size_t>(r)]) = sol(r);
    if (k == 3) free_theta = theta;
    if (!theta.allFinite() || theta(kB) < 0.0 || theta(kC) < 0.0) continue;
    const double obj = theta.dot(gs * theta) - 2.0 * theta.dot(hs);
    if (obj < best_obj) {
      best_obj = obj;
      best = theta;
    }
  }
  const Vec3 theta = best.array() / s.array();

  FitResult out;
  out.params.a = theta(kA);
  out.params.b = theta(kB);
  out.params.c_ref = theta(kC);
  out.params.d = d;
  out.params.tau_ref = tau_ref;
  out.theta_free = free_theta.array() / s.array();
  const Mat3 inv_s = gs.ldlt().solve(Mat3::Identity());
  out.cov_unit = inv_s.array() / (s * s.transpose()).array();
  out.ssr = (y - theta(kA) - theta(kB) * tau.square() - theta(kC) * e).square().sum();
  out.points = n;
  return out;
}

double ModelFitter::grid_d(int i) const noexcept {
  const int pts = std::max(options_.grid_points, 2);
  const double ratio = std::log(d_max_ / d_min_) / (pts - 1);
  return std::min(d_min_ * std::exp(ratio * i), d_max_);
}

CurveSamples ModelFitter::sample_curves(const double* tau, const double* y, std::size_t n, double noise_std,
                                        double tuned_d, double origin_h, Eigen::Index count, std::uint64_t seed) {
  const int pts = std::max(options_.grid_points, 2);
  std::vector<FitResult> fits;
  fits.reserve(static_cast<std::size_t>(pts) + 1);
  fits.push_back(solve_linear(tau, y, n, std::clamp(tuned_d, d_min_, d_max_)));
  for (int i = 0; i < pts; ++i) fits.push_back(solve_linear(tau, y, n, grid_d(i)));
  const Eigen::Index h = static_cast<Eigen::Index>(fits.size());

  CurveSamples out;
  out.tau_ref = fits[0].params.tau_ref;
  out.origin_h = origin_h;
  out.time_scale_h = options_.time_scale_h;
  out.d.resize(h);
  out.probability.resize(h);
  for (Eigen::Index j = 0; j < h; ++j) {
    out.d(j) = fits[static_cast<std::size_t>(j)].params.d;
    out.probability(j) = fits[static_cast<std::size_t>(j)].ssr;
  }
  // Profile likelihood, prior uniform in log D (the grid is log-spaced).
  const double var = noise_std * noise_std;
  out.probability = (-(out.probability - out.probability.minCoeff()) / (2.0 * var)).exp();
  out.probability /= out.probability.sum();

  // Square roots of the conditional covariances σ²(ΦᵀΦ)⁻¹.
  std::vector<Eigen::Matrix3d> chol(fits.size());
  for (std::size_t j = 0; j < fits.size(); ++j) {
    const Eigen::Matrix3d cov = var * fits[j].cov_unit;
    const Eigen::LLT<Eigen::Matrix3d> llt(cov);
    if (llt.info() == Eigen::Success && cov.allFinite()) {
      chol[j] = llt.matrixL();
    } else {
      chol[j] = cov.diagonal().cwiseAbs().cwiseSqrt().asDiagonal();
    }
  }

  std::mt19937_64 rng(seed);
  NormalStream normal(rng);
  Eigen::ArrayXd cdf(h);
  double cum = 0.0;
  for (Eigen::Index j = 0; j < h; ++j) cdf(j) = (cum += out.probability(j));
  out.b.resize(count);
  out.c_ref.resize(count);
  out.hypothesis.resize(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    const double u = uniform01(rng) * cum;
    Eigen::Index j = 0;
    while (j + 1 < h && cdf(j) <= u) ++j;
    const FitResult& f = fits[static_cast<std::size_t>(j)];
    out.hypothesis(i) = static_cast<int>(j);
    out.b(i) = f.params.b;
    out.c_ref(i) = f.params.c_ref;
    for (int attempt = 0; attempt < 16; ++attempt) {
      const Eigen::Vector3d z(normal(), normal(), normal());
      const Eigen::Vector3d theta = f.theta_free + chol[static_cast<std::size_t>(j)] * z;
      if (theta(kB) >= 0.0 && theta(kC) >= 0.0 && theta.allFinite()) {
        out.b(i) = theta(kB);
        out.c_ref(i) = theta(kC);
        break;
      }
    }
  }
  return out;
}

FitResult ModelFitter::fit(const double* tau_ptr, const double* y_ptr, std::size_t n, double warm_d, bool run_grid) {
  assert(n >= 5);
  FitResult best;
  if (run_grid || !(warm_d >= d_min_ && warm_d <= d_max_)) {
    // Sane initial guess: the best of a log-spaced grid over [D_min, D_max].
    const int pts = std::max(options_.grid_points, 2);
    best.ssr = std::numeric_limits<double>::infinity();
    for (int i = 0; i < pts; ++i) {
      const FitResult cand = solve_linear(tau_ptr, y_ptr, n, grid_d(i));
      if (cand.ssr < best.ssr) best = cand;
    }
    if (run_grid && warm_d >= d_min_ && warm_d <= d_max_) {
      const FitResult warm = solve_linear(tau_ptr, y_ptr, n, warm_d);
      if (warm.ssr <= best.ssr) best = warm;
    }
  } else {
    best = solve_linear(tau_ptr, y_ptr, n, warm_d);
  }

  // Bounded Levenberg–Marquardt on D (variable projection): take the D-component of the damped joint
  // Gauss–Newton step on (A, B, C_r, D), re-solve the linear part exactly, accept only on decrease.
  const Eigen::Index m = static_cast<Eigen::Index>(n);
  const Eigen::Map<const Eigen::ArrayXd> tau(tau_ptr, m);
  const Eigen::Map<const Eigen::ArrayXd> y(y_ptr, m);
  double mu = 1e-3;
  for (int it = 0; it < options_.lm_iterations; ++it) {
    const ModelParameters& p = best.params;
    if (!(p.c_ref > 0.0)) break;  // D is not identifiable without the exponential term
    Eigen::ArrayXd::SegmentReturnType e = exp_col_.head(m);
    Eigen::ArrayXd::SegmentReturnType jd = jd_col_.head(m);
    Eigen::ArrayXd::SegmentReturnType r = res_col_.head(m);
    e = ((tau - p.tau_ref) * p.d).exp();
    jd = p.c_ref * (tau - p.tau_ref) * e;
    r = y - p.a - p.b * tau.square() - p.c_ref * e;
    // Jacobian columns of the model wrt (A, B, C_r, D): 1, τ², e, C_r (τ − τ_r) e.
    Mat4 nmat;
    Vec4 grad;
    nmat(kA, kA) = static_cast<double>(n);
    nmat(kA, kB) = tau.square().sum();
    nmat(kA, kC) = e.sum();
    nmat(kA, kD) = jd.sum();
    nmat(kB, kB) = tau.square().square().sum();
    nmat(kB, kC) = (tau.square() * e).sum();
    nmat(kB, kD) = (tau.square() * jd).sum();
    nmat(kC, kC) = e.square().sum();
    nmat(kC, kD) = (e * jd).sum();
    nmat(kD, kD) = jd.square().sum();
    nmat.triangularView<Eigen::StrictlyLower>() = nmat.transpose().triangularView<Eigen::StrictlyLower>();
    grad(kA) = r.sum();
    grad(kB) = (tau.square() * r).sum();
    grad(kC) = (e * r).sum();
    grad(kD) = (jd * r).sum();
    Vec4 s;
    for (Eigen::Index j = 0; j < 4; ++j) s(j) = nmat(j, j) > 0.0 ? std::sqrt(nmat(j, j)) : 1.0;
    const Mat4 ns = nmat.array() / (s * s.transpose()).array();
    const Vec4 gs = grad.array() / s.array();
    bool accepted = false;
    for (int attempt = 0; attempt < 5 && !accepted; ++attempt) {
      Mat4 damped = ns;
      damped.diagonal().array() += mu + options_.ridge;
      const Vec4 step = damped.ldlt().solve(gs);
      const double step_d = step(kD) / s(kD);
      if (!std::isfinite(step_d)) break;
      const double d_new = std::clamp(p.d + step_d, d_min_, d_max_);
      if (d_new == p.d) break;
      const FitResult cand = solve_linear(tau_ptr, y_ptr, n, d_new);
      if (cand.ssr < best.ssr) {
        best = cand;
        mu = std::max(mu * 0.3, 1e-9);
        accepted = true;
      } else {
        mu *= 10.0;
      }
    }
    if (!accepted) break;
  }
  return best;
}

}  // namespace phm::prognostics
