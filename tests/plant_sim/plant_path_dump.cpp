// Prints, to the last bit (hexadecimal floats), what a few pair tests produce on each plant path:
// every acquired sample (as a checksum of its bits) and the noise-free RMS. Built twice, against
// the plant library of this build and from the plant's sources at -O0 (a Debug build), so that
// plant_opt_level_identity.sh can check that the results do not depend on the optimisation level.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "phm/plant_sim/plant_sim.hpp"

namespace {

std::uint64_t fnv(const std::vector<float>& v, std::uint64_t h) {
  for (float x : v) {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    for (int k = 0; k < 4; ++k) {
      h ^= (b >> (8 * k)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  return h;
}

void dump(const char* name, phm::plant::PlantPath path, phm::plant::ExecutionMode mode, double wf, std::uint64_t seed) {
  using namespace phm::plant;
  HealthState mon;
  mon.fault_ratio[1] = wf;
  TestOptions o;
  o.seed = seed;
  o.execution = mode;
  apply_plant_path(path, o);
  const PairTestResult r = run_pair_test(default_params(), mon, HealthState{}, o);
  std::uint64_t h = 14695981039346656037ull;
  for (const AcquisitionWindow* w : {&r.monitored, &r.opposing})
    for (const std::vector<float>* v : {&w->i_a, &w->i_b, &w->i_c, &w->v_a, &w->v_b, &w->v_c, &w->ihat_a})
      h = fnv(*v, h);
  std::printf("%s samples %016llx rms %a %a %a i_f %a temp %a\n", name, static_cast<unsigned long long>(h),
              r.monitored_truth.phase_current_rms_a[0], r.monitored_truth.phase_current_rms_a[1],
              r.monitored_truth.phase_current_rms_a[2], r.monitored_truth.fault_current_rms_a,
              r.monitored_truth.mean_winding_temp_c);
}

}  // namespace

int main() {
  using phm::plant::ExecutionMode;
  using phm::plant::PlantPath;
  dump("fast-monolithic-0.3", PlantPath::kFast, ExecutionMode::kMonolithic, 0.3, 3);
  dump("fast-cosim-0.0", PlantPath::kFast, ExecutionMode::kCoSimulation, 0.0, 4);
  dump("reference-cosim-0.3", PlantPath::kReference, ExecutionMode::kCoSimulation, 0.3, 5);
  return 0;
}
