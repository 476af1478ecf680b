// Fixed-step exponential Runge-Kutta methods (see exponential_rk.hpp for the equations).

#include "exponential_rk.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace phm::plant::detail {

ExponentialRk::ExponentialRk(int n, int order, Residual residual, void* user, ExponentialPartition* linear)
    : n_(n), order_(order), residual_(residual), user_(user), lin_(linear) {
  if (order < 1 || order > 4) throw std::invalid_argument("ExponentialRk: order must be 1, 2, 3 or 4");
  if (n <= 0 || residual == nullptr || linear == nullptr) throw std::invalid_argument("ExponentialRk: bad arguments");
  for (auto* v : {&y0_, &n0_, &na_, &nb_, &nc_, &stage_, &base_}) v->assign(static_cast<std::size_t>(n), 0.0);
  for (auto& g : g_) g.assign(static_cast<std::size_t>(n), 0.0);
}

int ExponentialRk::eval(double t, const double* y, std::vector<double>& out) noexcept {
  ++residual_evals_;
  return residual_(t, y, out.data(), user_);
}

int ExponentialRk::terms(double h, bool from_y0, int m_from, int m_to, bool add, double* out) noexcept {
  const double* f[ExponentialPartition::kMaxForcing];
  for (int m = 0; m < ExponentialPartition::kMaxForcing; ++m) f[m] = g_[m].data();
  return lin_->evolve_terms(h, from_y0 ? y0_.data() : nullptr, f, m_from, m_to, add, out);
}

int ExponentialRk::step(double t, double h, double* y) noexcept {
  const std::size_t n = static_cast<std::size_t>(n_);
  std::copy(y, y + n_, y0_.begin());
  h_ = h;
  int rc = eval(t, y, n0_);
  if (rc != 0) return rc;
  const double ih = 1.0 / h;
  double* st = stage_.data();
  double* base = base_.data();
  std::copy(n0_.begin(), n0_.end(), g_[0].begin());
  // The propagation of y0 with the constant forcing N0 (e^{h'J} y0 + h' phi_1 N0) is shared by
  // every stage of the same length and by the final combination.
  switch (order_) {
    case 1:
      nforcing_ = 1;
      if ((rc = terms(h, true, 0, 1, false, y)) != 0) return rc;
      break;
    case 2:
      if ((rc = terms(h, true, 0, 1, false, base)) != 0 || (rc = eval(t + h, base, na_)) != 0) return rc;
      for (std::size_t i = 0; i < n; ++i) g_[1][i] = (na_[i] - n0_[i]) * ih;
      nforcing_ = 2;
      std::copy(base_.begin(), base_.end(), y);
      if ((rc = terms(h, false, 1, 2, true, y)) != 0) return rc;
      break;
    case 3:
      if ((rc = terms(0.5 * h, true, 0, 1, false, st)) != 0 || (rc = eval(t + 0.5 * h, st, na_)) != 0) return rc;
      for (std::size_t i = 0; i < n; ++i) g_[0][i] = 2.0 * na_[i] - n0_[i];
      if ((rc = terms(h, true, 0, 1, false, st)) != 0 || (rc = eval(t + h, st, nb_)) != 0) return rc;
      for (std::size_t i = 0; i < n; ++i) {
        g_[0][i] = n0_[i];
        g_[1][i] = (-3.0 * n0_[i] + 4.0 * na_[i] - nb_[i]) * ih;
        g_[2][i] = 2.0 * (n0_[i] - 2.0 * na_[i] + nb_[i]) * ih * ih;
      }
      nforcing_ = 3;
      if ((rc = terms(h, true, 0, 3, false, y)) != 0) return rc;
      break;
    default:  // 4
      if ((rc = terms(0.5 * h, true, 0, 1, false, base)) != 0 || (rc = eval(t + 0.5 * h, base, na_)) != 0) return rc;
      for (std::size_t i = 0; i < n; ++i) g_[1][i] = 4.0 * (na_[i] - n0_[i]) * ih;
      std::copy(base_.begin(), base_.end(), stage_.begin());
      if ((rc = terms(0.5 * h, false, 1, 2, true, st)) != 0 || (rc = eval(t + 0.5 * h, st, nb_)) != 0) return rc;
      if ((rc = terms(h, true, 0, 1, false, base)) != 0) return rc;
      for (std::size_t i = 0; i < n; ++i) g_[1][i] = 2.0 * (nb_[i] - n0_[i]) * ih;
      std::copy(base_.begin(), base_.end(), stage_.begin());
      if ((rc = terms(h, false, 1, 2, true, st)) != 0 || (rc = eval(t + h, st, nc_)) != 0) return rc;
      for (std::size_t i = 0; i < n; ++i) {
        g_[1][i] = (-3.0 * n0_[i] + 2.0 * na_[i] + 2.0 * nb_[i] - nc_[i]) * ih;
        g_[2][i] = 2.0 * (n0_[i] - na_[i] - nb_[i] + nc_[i]) * ih * ih;
      }
      nforcing_ = 3;
      std::copy(base_.begin(), base_.end(), y);
      if ((rc = terms(h, false, 1, 3, true, y)) != 0) return rc;
      break;
  }
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(y[i])) return 1;
  ++steps_;
  return 0;
}

int ExponentialRk::dense(double theta, double* out) noexcept {
  return terms(theta * h_, true, 0, nforcing_, false, out);
}

}  // namespace phm::plant::detail
