// lanes.hpp: four-lane double accumulation for the feature core's O(n) loops (internal header).
//
// GCC vector extensions: one v4d holds four independent partial sums, lane l taking the samples
// k = l (mod 4); the lanes are summed in a fixed order at the end. The compiler maps a v4d to two SSE2
// registers or one AVX register, with the same arithmetic per lane either way, so the results do not
// depend on the instruction set (no reassociation, no fused multiply-add).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

// Every function here that takes or returns a v4d is always-inline (also at -O0), and the files
// including this header pass no v4d to anything else (no lambdas, no function objects): GCC's note
// that a 32-byte vector argument changes the ABI without AVX concerns real calls, which do not happen,
// so it is off for the rest of the including (internal) file.
#pragma GCC diagnostic ignored "-Wpsabi"

// The O(n) loops that take and return v4d are compiled for AVX2 and for the x86-64 baseline, chosen
// at load time (GCC target_clones). A v4d may not cross from a function with the AVX2 target to one
// without it: a cloned function calls only always-inline helpers. PHM_FEATURE_BASELINE_ONLY compiles
// the baseline alone (tests/feature/feature_isa_identity.sh compares both builds' features).
#ifdef PHM_FEATURE_BASELINE_ONLY
#define PHM_FEATURE_CLONES
#else
#define PHM_FEATURE_CLONES __attribute__((target_clones("avx2", "default")))
#endif

namespace phm::feature::lanes {

typedef double v4d __attribute__((vector_size(32)));
typedef float v4f __attribute__((vector_size(16)));

inline __attribute__((always_inline)) v4d load4(const float* p) {
  v4f f;
  std::memcpy(&f, p, sizeof f);
  return __builtin_convertvector(f, v4d);
}
inline __attribute__((always_inline)) v4d load4(const double* p) {
  v4d d;
  std::memcpy(&d, p, sizeof d);
  return d;
}
inline __attribute__((always_inline)) double total(v4d v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// What reduce3 sums of each sample x: x itself or x^2. A compile-time choice, not a function object:
// a lambda's call operator is a function of its own, compiled without the AVX2 target; at -O2 it is
// inlined, but at -O0 (a Debug build) the AVX2 clone called it with the v4d in a register where the
// baseline code reads it from memory, and the sums were garbage (f1 = 0.00057 for 0.7307). Inside a
// cloned function a v4d goes only through the vector operators and the always-inline helpers here.
enum class Term { kValue, kSquare };

template <Term kTerm>
inline __attribute__((always_inline)) v4d term(v4d v) {
  if constexpr (kTerm == Term::kSquare) {
    return v * v;
  } else {
    return v;
  }
}

// sum_k term(x_pk) of three channels p of one length in one pass, lane-wise: lane l takes the
// samples k = l (mod 4), the tail (n mod 4) is summed apart and added to lane 0, the lanes are summed
// in a fixed order. Each channel has a chain of its own, so that one addition's latency does not bound
// the loop as in a pass per channel (docs/history/performance-pipeline.md, "Ninth pass"); a channel's sum is the one such
// a pass gives, to the bit.
template <Term kTerm>
inline __attribute__((always_inline)) std::array<double, 3> reduce3(std::span<const float> x0,
                                                                    std::span<const float> x1,
                                                                    std::span<const float> x2) {
  v4d a0 = {0.0, 0.0, 0.0, 0.0}, a1 = a0, a2 = a0;
  const std::size_t n = x0.size();
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    a0 += term<kTerm>(load4(x0.data() + k));
    a1 += term<kTerm>(load4(x1.data() + k));
    a2 += term<kTerm>(load4(x2.data() + k));
  }
  double t0 = 0.0, t1 = 0.0, t2 = 0.0;
  for (; k < n; ++k) {
    const v4d one0 = {static_cast<double>(x0[k]), 0.0, 0.0, 0.0};
    const v4d one1 = {static_cast<double>(x1[k]), 0.0, 0.0, 0.0};
    const v4d one2 = {static_cast<double>(x2[k]), 0.0, 0.0, 0.0};
    t0 += term<kTerm>(one0)[0];
    t1 += term<kTerm>(one1)[0];
    t2 += term<kTerm>(one2)[0];
  }
  a0[0] += t0;
  a1[0] += t1;
  a2[0] += t2;
  return {total(a0), total(a1), total(a2)};
}

inline __attribute__((always_inline)) std::array<double, 3> sum3(std::span<const float> x0, std::span<const float> x1,
                                                                 std::span<const float> x2) {
  return reduce3<Term::kValue>(x0, x1, x2);
}
inline __attribute__((always_inline)) std::array<double, 3> sum_of_squares3(std::span<const float> x0,
                                                                            std::span<const float> x1,
                                                                            std::span<const float> x2) {
  return reduce3<Term::kSquare>(x0, x1, x2);
}
// sum_k (x_pk - y_pk)^2 of three pairs of channels, all of one length.
inline __attribute__((always_inline)) std::array<double, 3> sum_of_squared_differences3(
    const std::span<const float> x[3], const std::span<const float> y[3]) {
  v4d acc[3] = {};
  const std::size_t n = x[0].size();
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    for (int p = 0; p < 3; ++p) {
      const v4d d = load4(x[p].data() + k) - load4(y[p].data() + k);
      acc[p] += d * d;
    }
  }
  for (; k < n; ++k) {
    for (int p = 0; p < 3; ++p) {
      const double d = static_cast<double>(x[p][k]) - static_cast<double>(y[p][k]);
      acc[p][0] += d * d;
    }
  }
  return {total(acc[0]), total(acc[1]), total(acc[2])};
}

// True when no sample is NaN or infinite. A float is not finite exactly when its eight exponent bits
// are all set (IEEE 754 binary32), which four integer lanes test without a branch per sample; the
// validation of every received window runs this over its nine channels on the service's loop
// (std::find_if with std::isfinite there was 9 % of that thread's time, docs/history/performance-pipeline.md).
inline bool all_finite(std::span<const float> x) {
  typedef int32_t v4i __attribute__((vector_size(16)));
  constexpr int32_t kExponent = 0x7f800000;
  const v4i mask = {kExponent, kExponent, kExponent, kExponent};
  v4i bad = {0, 0, 0, 0};
  const std::size_t n = x.size();
  std::size_t k = 0;
  for (; k + 16 <= n; k += 16) {
    v4i a, b, c, d;
    std::memcpy(&a, x.data() + k, sizeof a);
    std::memcpy(&b, x.data() + k + 4, sizeof b);
    std::memcpy(&c, x.data() + k + 8, sizeof c);
    std::memcpy(&d, x.data() + k + 12, sizeof d);
    bad |= ((a & mask) == mask) | ((b & mask) == mask) | ((c & mask) == mask) | ((d & mask) == mask);
  }
  for (; k + 4 <= n; k += 4) {
    v4i a;
    std::memcpy(&a, x.data() + k, sizeof a);
    bad |= (a & mask) == mask;
  }
  int32_t tail = 0;
  for (; k < n; ++k) {
    int32_t u;
    std::memcpy(&u, x.data() + k, sizeof u);
    tail |= (u & kExponent) == kExponent;
  }
  return (bad[0] | bad[1] | bad[2] | bad[3] | tail) == 0;
}

}  // namespace phm::feature::lanes
