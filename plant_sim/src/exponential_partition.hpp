// Exact solution of the linear fast partition of the averaged level (kExponentialMri):
//
//   y' = J y + p(t),   p(t) = sum_{k<K} F_k ((t - t_shift) / t_scale)^k   (MRIStep's forcing),
//
// with J block diagonal (a few small blocks of state indices, zero rows elsewhere). Over
// [t0, t0 + h], with p re-expanded in s = t - t0 as sum_m g_m s^m,
//
//   y(t0 + h) = e^{hJ} y(t0) + sum_m m! h^{m+1} phi_{m+1}(hJ) g_m,
//
// phi_0 = exp, phi_{k+1}(z) = (phi_k(z) - 1/k!) / z. Rows outside every block integrate the
// polynomial: y += sum_m g_m h^{m+1} / (m+1). The matrices e^{hJ}, phi_1..phi_3 come from one
// exponential of the augmented matrix [[hJ, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]
// (Eigen's scaling-and-squaring Pade, unsupported/MatrixFunctions), cached per (block, h): a few
// values of h per test (MRIStep's fixed slow step; the fast path's steps, half steps and the
// offsets of its acquisition points).
// Internal to plant_sim.
#pragma once

#include <array>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sundials_solvers.hpp"

namespace phm::plant::detail {

class ExponentialPartition final : public LinearFastPartition {
 public:
  static constexpr int kMaxForcing = 3;  // MRI-GARK-ERK33a needs 2 (g_ holds 3 rows)
  static constexpr int kMaxBlock = 16;

  explicit ExponentialPartition(int n);

  // Slot s holds one block at a time; (slot, key) identifies a J stored with define().
  bool has(int slot, int key) const { return defined_.count({slot, key}) != 0; }
  void define(int slot, int key, std::vector<int> idx, const Eigen::MatrixXd& j);
  void activate(int slot, int key);

  int evolve(double t0, double t1, double tshift, double tscale, const double* const* forcing, int nforcing,
             double* y) noexcept override;
  // The fast path's form (exponential_rk.hpp), the forcing already expanded in s = t - t0, one
  // term range at a time:
  //   out (+)= [y_in ? e^{hJ} y_in : 0] + sum_{m_from <= m < m_to} m! h^{m+1} phi_{m+1}(hJ) g[m]
  // on the block rows, and out (+)= [y_in] + sum_m h^{m+1} / (m+1) g[m] on the others; "+=" with
  // add. y_in requires m_from == 0. One product per block with the columns of
  // [e^{hJ} P_0 P_1 P_2] it needs.
  int evolve_terms(double h, const double* y_in, const double* const* g, int m_from, int m_to, bool add,
                   double* out) noexcept;
  void apply(const double* y, double* jy) const noexcept override;
  // yd -= J y (the slow partition f - J y).
  void subtract(const double* y, double* yd) const noexcept;
  // Writes the active J into a zeroed n x n column-major matrix (the implicit part of kArkImex).
  void fill_dense(double* a) const noexcept;
  // Incremented whenever activate() changes an active block (the Jacobian must be re-read).
  long version() const { return version_; }

 private:
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBlock, kMaxBlock>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBlock, 1>;
  struct Propagators {
    double h = 0.0;
    Mat e;                           // e^{hJ}
    std::array<Mat, kMaxForcing> p;  // m! h^{m+1} phi_{m+1}(hJ)
    std::vector<double> stacked;     // column-major m x (1 + kMaxForcing) m: [e p_0 p_1 p_2]
  };
  struct Block {
    std::vector<int> idx;
    Mat j;
    std::vector<Propagators> cache;
    std::vector<double> cache_h;  // cache[k].h, compact for the lookup
  };
  const Propagators& propagators(Block& b, double h);

  int n_;
  std::map<std::pair<int, int>, Block> defined_;
  std::vector<Block*> active_;  // per slot
  std::vector<double> g_;       // kMaxForcing x n
  std::vector<char> in_block_;  // rows covered by an active block
  std::vector<int> free_rows_;  // the others
  long version_ = 0;
};

}  // namespace phm::plant::detail
