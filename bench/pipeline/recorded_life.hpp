// recorded_life.hpp: one degrading plant life recorded once into a file of the build dir, for
// phm-pipeline-bench and phm-fit-compare (bench/pipeline).
#pragma once

#include "phm/plant_sim/pair_test.hpp"
#include "phm/plant_sim/params.hpp"

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace phm::bench {

struct Recorded {
  double flight_hours = 0.0;
  std::vector<float> ch[9];
};

// One life of `n` windows, flight hours 0 .. 430: healthy for the first 55 % (the anomaly detector's
// baseline of 100 values must be healthy, docs/services/anomaly.md), then W_f of phase a rising
// linearly to 0.6, the end of life (docs/plant-model.md).
inline std::vector<Recorded> record_life(std::size_t n, uint64_t seed) {
  std::vector<Recorded> out;
  const plant::PlantParams params = plant::default_params();
  for (std::size_t k = 0; k < n; ++k) {
    plant::HealthState mon;
    const double onset = 0.55 * static_cast<double>(n - 1);
    const double x = static_cast<double>(k);
    mon.fault_ratio[0] = x <= onset ? 0.0 : 0.6 * (x - onset) / (static_cast<double>(n - 1) - onset);
    plant::TestOptions opt;
    opt.seed = seed * 1000 + k;
    const plant::PairTestResult r = plant::run_pair_test(params, mon, plant::HealthState{}, opt);
    Recorded w;
    w.flight_hours = 430.0 * static_cast<double>(k) / static_cast<double>(n - 1);
    const std::vector<float>* src[9] = {&r.monitored.i_a,    &r.monitored.i_b,    &r.monitored.i_c,
                                        &r.monitored.v_a,    &r.monitored.v_b,    &r.monitored.v_c,
                                        &r.monitored.ihat_a, &r.monitored.ihat_b, &r.monitored.ihat_c};
    for (int c = 0; c < 9; ++c) w.ch[c] = *src[c];
    out.push_back(std::move(w));
  }
  return out;
}

inline void save(const std::string& path, const std::vector<Recorded>& life) {
  std::ofstream f(path, std::ios::binary);
  const uint64_t n = life.size();
  f.write(reinterpret_cast<const char*>(&n), sizeof n);
  for (const Recorded& w : life) {
    f.write(reinterpret_cast<const char*>(&w.flight_hours), sizeof w.flight_hours);
    for (const auto& c : w.ch) {
      const uint64_t m = c.size();
      f.write(reinterpret_cast<const char*>(&m), sizeof m);
      f.write(reinterpret_cast<const char*>(c.data()), static_cast<std::streamsize>(m * sizeof(float)));
    }
  }
}

inline std::optional<std::vector<Recorded>> load(const std::string& path, std::size_t n) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  uint64_t count = 0;
  f.read(reinterpret_cast<char*>(&count), sizeof count);
  if (count != n) return std::nullopt;
  std::vector<Recorded> life(count);
  for (Recorded& w : life) {
    f.read(reinterpret_cast<char*>(&w.flight_hours), sizeof w.flight_hours);
    for (auto& c : w.ch) {
      uint64_t m = 0;
      f.read(reinterpret_cast<char*>(&m), sizeof m);
      c.resize(m);
      f.read(reinterpret_cast<char*>(c.data()), static_cast<std::streamsize>(m * sizeof(float)));
    }
  }
  if (!f) return std::nullopt;
  return life;
}

}  // namespace phm::bench
