// Random variates for the filter and the predictor, drawn from std::mt19937_64 only (no distribution objects
// with hidden cached state, no implementation-defined algorithms), so that a saved engine state reproduces
// the sequence exactly on every standard library.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

namespace phm::prognostics {

// SplitMix64 finaliser: decorrelates derived seeds (a prediction's from the filter's, a future's from its index).
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// 53 random bits → [0, 1).
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// One point uniform in the unit disc minus the origin (rejection; one 64-bit draw per try, 32 bits a side).
inline void polar_pair(std::mt19937_64& rng, double& u, double& v, double& s) {
  do {
    const std::uint64_t bits = rng();
    u = static_cast<double>(bits >> 32) * 0x1.0p-31 - 1.0;
    v = static_cast<double>(bits & 0xffffffffULL) * 0x1.0p-31 - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
}

// The polar method's factor f = √(−2 ln s / s) of one point, computed as Eigen computes it one coefficient at
// a time (NormalBatch's batches end so; variate_stream.hpp).
inline double polar_factor(double s) { return std::sqrt(-2.0 * std::log(s) / s); }

// The engine as a source of variates: uniform01 and the polar method's accepted points, drawn from it
// directly. ParticleFilter draws through a source so that Prognoser::initialize can hand it the same
// engine output produced ahead by a second thread (variate_stream.hpp): the variates, and so the filter,
// are the same.
struct EngineVariates {
  std::mt19937_64& rng;
  double uniform01() { return phm::prognostics::uniform01(rng); }
  void polar_pair(double& u, double& v, double& s) { phm::prognostics::polar_pair(rng, u, v, s); }
};

// Batches of N(0, 1) variates by the Marsaglia polar method: the rejection loop is serial, the transform
// f = √(−2 ln s / s) is vectorised over the batch. Scratch is sized once; fill_from() does not allocate.
class NormalBatch {
 public:
  explicit NormalBatch(Eigen::Index capacity)
      : u_((capacity + 1) / 2), v_((capacity + 1) / 2), s_((capacity + 1) / 2) {}

  // Source: uniform01() and polar_pair(u, v, s) as EngineVariates; polar_points(u, v, s, n), when it has it,
  // is n polar_pair() calls; normals(out, n), when it has it, is this whole function (variate_stream.hpp).
  template <class Source>
  void fill_from(Source& source, Eigen::ArrayXd& out) {
    const Eigen::Index n = out.size();
    if constexpr (requires { source.normals(out.data(), std::size_t{1}); }) {
      source.normals(out.data(), static_cast<std::size_t>(n));
      return;
    }
    const Eigen::Index pairs = (n + 1) / 2;
    Eigen::ArrayXd::SegmentReturnType u = u_.head(pairs);
    Eigen::ArrayXd::SegmentReturnType v = v_.head(pairs);
    Eigen::ArrayXd::SegmentReturnType s = s_.head(pairs);
    if constexpr (requires { source.polar_points(u.data(), v.data(), s.data(), std::size_t{1}); }) {
      source.polar_points(u.data(), v.data(), s.data(), static_cast<std::size_t>(pairs));
    } else {
      for (Eigen::Index i = 0; i < pairs; ++i) source.polar_pair(u(i), v(i), s(i));
    }
    s = (-2.0 * s.log() / s).sqrt();
    out.head(n / 2) = u.head(n / 2) * s.head(n / 2);
    out.segment(n / 2, pairs) = v * s;
  }

 private:
  Eigen::ArrayXd u_;
  Eigen::ArrayXd v_;
  Eigen::ArrayXd s_;
};

// Scalar N(0, 1) stream (keeps the second variate of each pair for the next call; local use only).
class NormalStream {
 public:
  explicit NormalStream(std::mt19937_64& rng) : rng_(rng) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    polar_pair(rng_, u, v, s);
    const double f = polar_factor(s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  std::mt19937_64& rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace phm::prognostics
