// features.cpp: Eq. 14-16 and Eq. 28 of the paper, and the symmetrical-component indicators.
#include "phm/feature/features.hpp"

#include "lanes.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace phm::feature {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Eq. 15, accumulated in double so that float extremes cannot overflow: the RMS of three channels of
// one length in one pass (lanes::sum_of_squares3, the same sums as one channel at a time). Both
// reductions are compiled for AVX2 and for the x86-64 baseline, chosen at load time: the same
// arithmetic per lane (lanes.hpp).
PHM_FEATURE_CLONES std::array<double, 3> rms3(std::span<const float> a, std::span<const float> b,
                                              std::span<const float> c) {
  const std::array<double, 3> ss = lanes::sum_of_squares3(a, b, c);
  const double n = static_cast<double>(a.size());
  return {std::sqrt(ss[0] / n), std::sqrt(ss[1] / n), std::sqrt(ss[2] / n)};
}

// RMS of x_p - y_p, p = 0, 1, 2, all of one length.
PHM_FEATURE_CLONES std::array<double, 3> rms_difference3(const std::span<const float> x[3],
                                                         const std::span<const float> y[3]) {
  const std::array<double, 3> ss = lanes::sum_of_squared_differences3(x, y);
  const double n = static_cast<double>(x[0].size());
  return {std::sqrt(ss[0] / n), std::sqrt(ss[1] / n), std::sqrt(ss[2] / n)};
}

double std_of_three(const std::array<double, 3>& r, StdKind kind) {
  const double m = (r[0] + r[1] + r[2]) / 3.0;
  const double ss = (r[0] - m) * (r[0] - m) + (r[1] - m) * (r[1] - m) + (r[2] - m) * (r[2] - m);
  return std::sqrt(ss / (kind == StdKind::kSample ? 2.0 : 3.0));
}

}  // namespace

Features compute_features(const WindowView& w, const FeatureOptions& options) {
  const std::size_t n = w.sample_count();
  assert(w.i_b.size() == n && w.i_c.size() == n && n >= 4);
  assert(std::isfinite(w.sample_rate_hz) && w.sample_rate_hz > 0.0);
  Features f;

  // Eq. 14-16.
  f.rms_a = rms3(w.i_a, w.i_b, w.i_c);
  const std::array<double, 3> d_rms = {std::abs(f.rms_a[0] - f.rms_a[1]), std::abs(f.rms_a[0] - f.rms_a[2]),
                                       std::abs(f.rms_a[1] - f.rms_a[2])};
  f.f1 = (f.rms_a[0] + f.rms_a[1] + f.rms_a[2]) / 3.0;
  f.f2 = (d_rms[0] + d_rms[1] + d_rms[2]) / 3.0;
  f.f3 = *std::max_element(d_rms.begin(), d_rms.end()) - *std::min_element(d_rms.begin(), d_rms.end());

  const bool voltages = w.has_voltages() && w.v_a.size() == n && w.v_b.size() == n && w.v_c.size() == n;
  const bool ihat = w.has_theoretical_currents() && w.ihat_a.size() == n && w.ihat_b.size() == n &&
                    w.ihat_c.size() == n;

  // Eq. 28: spread over the phases of the voltage-normalised residual RMS.
  if (voltages && ihat) {
    const std::span<const float> i[3] = {w.i_a, w.i_b, w.i_c}, ihat[3] = {w.ihat_a, w.ihat_b, w.ihat_c};
    const std::array<double, 3> d = rms_difference3(i, ihat), v = rms3(w.v_a, w.v_b, w.v_c);
    const std::array<double, 3> r = {d[0] / (v[0] + options.v_off_v), d[1] / (v[1] + options.v_off_v),
                                     d[2] / (v[2] + options.v_off_v)};
    f.fv = std_of_three(r, options.fv_std);
  }

  // Symmetrical components of the fundamental.
  const bool reference = options.refinement == Refinement::kBrent;
  const FundamentalFit fund = reference ? estimate_fundamental_brent(w.i_a, w.i_b, w.i_c, options.min_cycles)
                                        : estimate_fundamental(w.i_a, w.i_b, w.i_c, options.min_cycles);
  f.sequence_status = fund.status;
  f.electrical_cycles = fund.cycles;
  if (fund.status == SequenceStatus::kNoAlternatingSignal) return f;
  f.fundamental_hz = (fund.forward_rotation ? 1.0 : -1.0) * fund.omega_rad_per_sample * w.sample_rate_hz /
                     (2.0 * std::numbers::pi);
  if (fund.status != SequenceStatus::kOk) return f;

  const SequenceComponents is = sequence_components(fund.phasors, fund.forward_rotation);
  f.i_pos_a = std::abs(is.positive);
  f.i_neg_a = std::abs(is.negative);
  f.neg_seq_ratio = f.i_pos_a > 0.0 ? f.i_neg_a / f.i_pos_a : kNaN;
  if (voltages && f.i_neg_a > options.min_neg_seq_current_a) {
    const auto fit = reference ? fit_phasors_reference : fit_phasors;
    const SequenceComponents vs = sequence_components(fit(w.v_a, w.v_b, w.v_c, fund.omega_rad_per_sample),
                                                      fund.forward_rotation);
    f.z_neg_ohm = std::abs(vs.negative) / f.i_neg_a;
  }
  // Guard the published values: a degenerate fit must read as "not computable", not as a number.
  for (double* v : {&f.i_pos_a, &f.i_neg_a, &f.neg_seq_ratio, &f.z_neg_ohm}) {
    if (!std::isfinite(*v)) *v = kNaN;
  }
  return f;
}

const FeatureInfo* feature_info(std::string_view name) {
  for (const FeatureInfo& i : kFeatureTable) {
    if (i.name == name) return &i;
  }
  return nullptr;
}

bool is_feature_name(std::string_view name) { return feature_info(name) != nullptr; }

std::optional<std::string> check_feature_name(const std::string& name) {
  if (is_feature_name(name)) return std::nullopt;
  std::string known;
  for (std::string_view n : kFeatureNames) known += (known.empty() ? "" : ", ") + std::string(n);
  return "must be a feature name (" + known + "), not \"" + name + "\"";
}

std::optional<double> feature_value(const Features& f, std::string_view name) {
  const FeatureInfo* i = feature_info(name);
  if (i == nullptr) return std::nullopt;
  return f.*(i->member);
}

}  // namespace phm::feature
