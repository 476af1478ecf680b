// Exponential integration of the linear fast partition (see exponential_partition.hpp).

#include "exponential_partition.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <unsupported/Eigen/MatrixFunctions>

namespace phm::plant::detail {
namespace {

// acc (+)= A v for A column-major with M rows and `cols` columns. Every row sums in column order
// (c = 0, 1, ..), so the result does not depend on M's instance nor on the vector width: two rows
// per SSE2 operation (baseline x86-64; packed and scalar IEEE operations round alike, and no FMA).
using v2d = double __attribute__((vector_size(16)));
template <int M>
void column_product(const double* a, const double* v, int cols, bool add, double* acc) noexcept {
  constexpr int kPairs = M / 2;
  v2d s[kPairs > 0 ? kPairs : 1];
  double tail = 0.0;
  for (int p = 0; p < kPairs; ++p) {
    if (add) {
      std::memcpy(&s[p], acc + 2 * p, sizeof(v2d));
    } else {
      s[p] = v2d{0.0, 0.0};
    }
  }
  if constexpr (M % 2 == 1) tail = add ? acc[M - 1] : 0.0;
  for (int c = 0; c < cols; ++c, a += M) {
    const v2d vc = {v[c], v[c]};
    for (int p = 0; p < kPairs; ++p) {
      v2d x;
      std::memcpy(&x, a + 2 * p, sizeof(v2d));
      s[p] += x * vc;
    }
    if constexpr (M % 2 == 1) tail += a[M - 1] * v[c];
  }
  for (int p = 0; p < kPairs; ++p) std::memcpy(acc + 2 * p, &s[p], sizeof(v2d));
  if constexpr (M % 2 == 1) acc[M - 1] = tail;
}
void column_product(int m, const double* a, const double* v, int cols, bool add, double* acc) noexcept {
  switch (m) {
    case 9: column_product<9>(a, v, cols, add, acc); return;  // the electrical block
    case 8: column_product<8>(a, v, cols, add, acc); return;  // the same without a shorted-turn loop
    case 3: column_product<3>(a, v, cols, add, acc); return;  // the mechanical block
    default:
      if (!add)
        for (int r = 0; r < m; ++r) acc[r] = 0.0;
      for (int c = 0; c < cols; ++c, a += m)
        for (int r = 0; r < m; ++r) acc[r] += a[r] * v[c];
  }
}

}  // namespace

ExponentialPartition::ExponentialPartition(int n)
    : n_(n), g_(static_cast<std::size_t>(kMaxForcing * n), 0.0), in_block_(static_cast<std::size_t>(n), 0) {}

void ExponentialPartition::define(int slot, int key, std::vector<int> idx, const Eigen::MatrixXd& j) {
  if (idx.empty() || static_cast<int>(idx.size()) > kMaxBlock || j.rows() != static_cast<Eigen::Index>(idx.size()) ||
      j.cols() != j.rows())
    throw std::invalid_argument("ExponentialPartition::define: bad block");
  for (int i : idx)
    if (i < 0 || i >= n_) throw std::invalid_argument("ExponentialPartition::define: index out of range");
  Block b;
  b.idx = std::move(idx);
  b.j = j;
  defined_[{slot, key}] = std::move(b);
  ++version_;  // an active block may have been redefined in place
}

void ExponentialPartition::activate(int slot, int key) {
  auto it = defined_.find({slot, key});
  if (it == defined_.end()) throw std::logic_error("ExponentialPartition::activate: undefined block");
  if (slot < 0) throw std::invalid_argument("ExponentialPartition::activate: slot");
  if (static_cast<std::size_t>(slot) >= active_.size()) active_.resize(static_cast<std::size_t>(slot) + 1, nullptr);
  if (active_[static_cast<std::size_t>(slot)] == &it->second) return;
  active_[static_cast<std::size_t>(slot)] = &it->second;
  ++version_;
  std::fill(in_block_.begin(), in_block_.end(), 0);
  for (const Block* b : active_)
    if (b)
      for (int i : b->idx) in_block_[static_cast<std::size_t>(i)] = 1;
  free_rows_.clear();
  for (int i = 0; i < n_; ++i)
    if (!in_block_[static_cast<std::size_t>(i)]) free_rows_.push_back(i);
}

const ExponentialPartition::Propagators& ExponentialPartition::propagators(Block& b, double h) {
  for (std::size_t k = 0; k < b.cache_h.size(); ++k)
    if (b.cache_h[k] == h) return b.cache[k];
  for (const Propagators& c : b.cache)
    if (std::abs(c.h - h) <= 1e-12 * std::abs(h)) return c;
  const Eigen::Index m = b.j.rows();
  const Eigen::Index na = m * (kMaxForcing + 1);
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(na, na);
  aug.topLeftCorner(m, m) = h * b.j;
  for (int k = 0; k < kMaxForcing; ++k) aug.block(k * m, (k + 1) * m, m, m).setIdentity();
  const Eigen::MatrixXd ex = aug.exp();
  Propagators c;
  c.h = h;
  c.e = ex.topLeftCorner(m, m);
  double scale = h;  // m! h^{m+1}
  for (int k = 0; k < kMaxForcing; ++k) {
    c.p[static_cast<std::size_t>(k)] = scale * ex.block(0, (k + 1) * m, m, m);
    scale *= h * static_cast<double>(k + 1);
  }
  // Column-major: column q of [e p_0 p_1 p_2] at stacked[q m .. q m + m).
  c.stacked.assign(static_cast<std::size_t>(m * m * (kMaxForcing + 1)), 0.0);
  for (Eigen::Index q = 0; q < m; ++q)
    for (Eigen::Index r = 0; r < m; ++r) {
      c.stacked[static_cast<std::size_t>(q * m + r)] = c.e(r, q);
      for (int k = 0; k < kMaxForcing; ++k)
        c.stacked[static_cast<std::size_t>(((k + 1) * m + q) * m + r)] = c.p[static_cast<std::size_t>(k)](r, q);
    }
  b.cache_h.push_back(c.h);
  b.cache.push_back(std::move(c));
  return b.cache.back();
}

int ExponentialPartition::evolve(double t0, double t1, double tshift, double tscale, const double* const* forcing,
                                 int nforcing, double* y) noexcept {
  try {
    if (nforcing > kMaxForcing) return -1;
    const double h = t1 - t0;
    if (h == 0.0) return 0;
    // Re-expand the forcing polynomial in s = t - t0: g_m = sum_{k>=m} C(k,m) a^{k-m} F_k / tscale^m
    // (MRIStep starts every fast evolution at t_shift, so a = 0 and g_m = F_m / tscale^m).
    const double a = (t0 - tshift) / tscale;
    double coef[kMaxForcing][kMaxForcing] = {};  // coef[m][k]
    for (int m = 0; m < nforcing; ++m) {
      double inv_scale_m = 1.0;
      for (int q = 0; q < m; ++q) inv_scale_m /= tscale;
      for (int k = m; k < nforcing; ++k) {
        double binom = 1.0, a_pow = 1.0;
        for (int q = 0; q < m; ++q) binom = binom * static_cast<double>(k - q) / static_cast<double>(q + 1);
        for (int q = 0; q < k - m; ++q) a_pow *= a;
        coef[m][k] = binom * a_pow * inv_scale_m;
      }
    }
    double* g[kMaxForcing];
    for (int m = 0; m < kMaxForcing; ++m) g[m] = g_.data() + static_cast<std::size_t>(m) * static_cast<std::size_t>(n_);
    for (int m = 0; m < nforcing; ++m) {
      double* gm = g[m];
      for (int i = 0; i < n_; ++i) gm[i] = 0.0;
      for (int k = m; k < nforcing; ++k) {
        const double c = coef[m][k];
        if (c == 0.0) continue;
        const double* f = forcing[k];
        for (int i = 0; i < n_; ++i) gm[i] += c * f[i];
      }
    }
    // Rows outside the blocks: y' = p(t), integrated exactly.
    double w[kMaxForcing];
    double hp = h;
    for (int m = 0; m < nforcing; ++m) {
      w[m] = hp / static_cast<double>(m + 1);
      hp *= h;
    }
    for (int i = 0; i < n_; ++i) {
      if (in_block_[static_cast<std::size_t>(i)]) continue;
      double d = 0.0;
      for (int m = 0; m < nforcing; ++m) d += w[m] * g[m][i];
      y[i] += d;
    }
    // Block rows: y_b <- e^{hJ} y_b + sum_m P_m g_m,b.
    for (Block* b : active_) {
      if (!b) continue;
      const Propagators& pr = propagators(*b, h);
      const int m = static_cast<int>(b->idx.size());
      double y0[kMaxBlock], gb[kMaxForcing][kMaxBlock];
      for (int r = 0; r < m; ++r) {
        const int i = b->idx[static_cast<std::size_t>(r)];
        y0[r] = y[i];
        for (int q = 0; q < nforcing; ++q) gb[q][r] = g[q][i];
      }
      for (int r = 0; r < m; ++r) {
        double acc = 0.0;
        for (int c = 0; c < m; ++c) acc += pr.e(r, c) * y0[c];
        for (int q = 0; q < nforcing; ++q) {
          const Mat& p = pr.p[static_cast<std::size_t>(q)];
          for (int c = 0; c < m; ++c) acc += p(r, c) * gb[q][c];
        }
        y[b->idx[static_cast<std::size_t>(r)]] = acc;
      }
    }
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(y[i])) return 1;
    return 0;
  } catch (...) {
    return -1;
  }
}

int ExponentialPartition::evolve_terms(double h, const double* y_in, const double* const* g, int m_from, int m_to,
                                       bool add, double* out) noexcept {
  try {
    if (m_from < 0 || m_to > kMaxForcing || m_from > m_to || (y_in && m_from != 0)) return -1;
    // Rows outside the blocks: y' = p(s), integrated exactly.
    double w[kMaxForcing];
    double hp = h;
    for (int m = 0; m < m_to; ++m) {
      w[m] = hp / static_cast<double>(m + 1);
      hp *= h;
    }
    for (int i : free_rows_) {
      double d = add ? out[i] : 0.0;
      if (y_in) d += y_in[i];
      for (int m = m_from; m < m_to; ++m) d += w[m] * g[m][i];
      out[i] = d;
    }
    for (Block* b : active_) {
      if (!b) continue;
      const Propagators& pr = propagators(*b, h);
      const int m = static_cast<int>(b->idx.size());
      const int c0 = y_in ? 0 : (m_from + 1) * m, c1 = (m_to + 1) * m;
      double v[kMaxBlock * (kMaxForcing + 1)];
      for (int r = 0; r < m; ++r) {
        const auto i = static_cast<std::size_t>(b->idx[static_cast<std::size_t>(r)]);
        if (y_in) v[r] = y_in[i];
        for (int q = m_from; q < m_to; ++q) v[(q + 1) * m + r - c0] = g[q][i];
      }
      double acc[kMaxBlock] = {};
      if (add)
        for (int r = 0; r < m; ++r) acc[r] = out[b->idx[static_cast<std::size_t>(r)]];
      column_product(m, pr.stacked.data() + static_cast<std::ptrdiff_t>(c0) * m, v, c1 - c0, add, acc);
      for (int r = 0; r < m; ++r) out[b->idx[static_cast<std::size_t>(r)]] = acc[r];
    }
    return 0;
  } catch (...) {
    return -1;
  }
}

void ExponentialPartition::apply(const double* y, double* jy) const noexcept {
  for (int i = 0; i < n_; ++i) jy[i] = 0.0;
  for (const Block* b : active_) {
    if (!b) continue;
    const Eigen::Index m = static_cast<Eigen::Index>(b->idx.size());
    for (Eigen::Index r = 0; r < m; ++r) {
      double s = 0.0;
      for (Eigen::Index c = 0; c < m; ++c) s += b->j(r, c) * y[b->idx[static_cast<std::size_t>(c)]];
      jy[b->idx[static_cast<std::size_t>(r)]] = s;
    }
  }
}

}  // namespace phm::plant::detail

namespace phm::plant::detail {
void ExponentialPartition::subtract(const double* y, double* yd) const noexcept {
  for (const Block* b : active_) {
    if (!b) continue;
    const int m = static_cast<int>(b->idx.size());
    double x[kMaxBlock], acc[kMaxBlock];
    for (int c = 0; c < m; ++c) x[c] = y[b->idx[static_cast<std::size_t>(c)]];
    column_product(m, b->j.data(), x, m, false, acc);  // Mat is column-major with leading dimension m
    for (int r = 0; r < m; ++r) yd[b->idx[static_cast<std::size_t>(r)]] -= acc[r];
  }
}
}  // namespace phm::plant::detail

namespace phm::plant::detail {
void ExponentialPartition::fill_dense(double* a) const noexcept {
  for (const Block* b : active_) {
    if (!b) continue;
    const int m = static_cast<int>(b->idx.size());
    for (int c = 0; c < m; ++c)
      for (int r = 0; r < m; ++r)
        a[static_cast<std::size_t>(b->idx[static_cast<std::size_t>(c)]) * static_cast<std::size_t>(n_) +
          static_cast<std::size_t>(b->idx[static_cast<std::size_t>(r)])] = b->j(r, c);
  }
}
}  // namespace phm::plant::detail
