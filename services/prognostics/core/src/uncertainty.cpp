// Weighted percentiles of particle clouds (see uncertainty.hpp).
#include "phm/prognostics/uncertainty.hpp"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <vector>

namespace phm::prognostics {

double WeightedSamplesView::percentile(double q) const {
  assert(values.size() == weights.size() && values.size() > 0);
  assert(q > 0.0 && q <= 1.0);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(values.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  // Stable sort: ties keep index order, so the result is deterministic.
  std::stable_sort(order.begin(), order.end(),
                   [this](Eigen::Index l, Eigen::Index r) { return values(l) < values(r); });
  const double total = weights.sum();
  double cum = 0.0;
  for (const Eigen::Index i : order) {
    cum += weights(i);
    if (cum >= q * total) return values(i);
  }
  return values(order.back());  // rounding: the last sample carries the remaining mass
}

Percentiles WeightedSamplesView::percentiles() const {
  return Percentiles{percentile(0.05), percentile(0.50), percentile(0.95)};
}

}  // namespace phm::prognostics
