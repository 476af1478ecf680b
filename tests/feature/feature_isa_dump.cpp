// feature_isa_dump.cpp: every feature of a fixed set of windows, printed exactly (%a), for
// feature_isa_identity.sh. Built twice: against phm_feature_core, whose O(n) loops dispatch to AVX2
// where the CPU has it, and from the same sources with PHM_FEATURE_BASELINE_ONLY (x86-64 baseline
// only). The two outputs must be identical: the lanes do the same arithmetic on either instruction
// set (services/feature/core/src/lanes.hpp), so a service's features do not depend on its CPU.
#include <cstdio>

#include "phm/feature/features.hpp"
#include "phm/feature/window.hpp"
#include "phm/plant_sim/pair_test.hpp"
#include "signals.hpp"

namespace {

using namespace phm::feature;

void print(const char* name, const WindowView& w) {
  if (const auto r = validate_window(w, ValidationLimits{})) {
    std::printf("%s rejected %s\n", name, r->message.c_str());
    return;
  }
  const Features f = compute_features(w, FeatureOptions{});
  std::printf("%s %a %a %a %a %a %a %a %a %a %a %a %a %a %d\n", name, f.rms_a[0], f.rms_a[1], f.rms_a[2], f.f1, f.f2,
              f.f3, f.fv, f.i_pos_a, f.i_neg_a, f.neg_seq_ratio, f.z_neg_ohm, f.fundamental_hz, f.electrical_cycles,
              static_cast<int>(f.sequence_status));
}

}  // namespace

int main() {
  __builtin_cpu_init();
  std::printf("cpu %s\n", __builtin_cpu_supports("avx2") ? "avx2" : "no-avx2");
  // Plant windows (§3, §4 test, §4.1 variations): voltages and theoretical currents included.
  for (double fault : {0.0, 0.15, 0.3, 0.45, 0.6}) {
    for (std::uint64_t seed : {1u, 2u}) {
      phm::plant::HealthState monitored, opposing;
      monitored.fault_ratio = {fault, 0.0, 0.0};
      phm::plant::TestOptions options;
      options.seed = seed;
      const auto r = phm::plant::run_pair_test(phm::plant::default_params(), monitored, opposing, options);
      char name[64];
      std::snprintf(name, sizeof name, "plant_%.2f_%llu", fault, static_cast<unsigned long long>(seed));
      print(name, make_view(r.monitored, "ema_left", seed, 1.0));
    }
  }
  // Synthetic sets of lengths that are no multiple of the loops' 4 or 16 samples.
  const double fs = 10000.0;
  const phm::feature::test::ThreePhase sets[] = {phm::feature::test::unbalanced(5003, fs, 61.0, 3.0, 2.5, 2.9),
                                                 phm::feature::test::unbalanced(4999, fs, 250.0, 1e-3, 1e-3, 2e-3),
                                                 phm::feature::test::sequence_set(1001, fs, 40.0, {5.0, 1.0},
                                                                                  {0.3, -0.2}, 0.7),
                                                 phm::feature::test::sequence_set(4097, fs, 1200.0, {2.0, 0.0},
                                                                                  {0.0, 0.0}, -0.1)};
  int k = 0;
  for (const auto& s : sets) {
    WindowView w = phm::feature::test::view_of(s, fs);
    w.v_a = s.b;
    w.v_b = s.c;
    w.v_c = s.a;  // voltages: the same set shifted by a phase
    w.ihat_a = s.c;
    w.ihat_b = s.a;
    w.ihat_c = s.b;
    char name[32];
    std::snprintf(name, sizeof name, "synthetic_%d", k++);
    print(name, w);
  }
  return 0;
}
