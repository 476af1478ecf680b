// anomaly_error_rates: prints the measured type I / type II error rates and delays of both detectors on
// seeded synthetic series (docs/services/anomaly.md quotes its output).
// Usage: anomaly_error_rates [series=200]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "error_rates.hpp"

int main(int argc, char** argv) {
  using namespace phm::anomaly;
  using namespace phm::anomaly::test;
  const std::size_t series = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 200;
  std::printf("| detector | per-decision type I | per-series false alarm (300 decisions) | step 0.1: "
              "false alarm before / missed / mean, p95, max delay (samples) | growth: early / type II "
              "(missed by W_f 0.2) / mean W_f at detection |\n|---|---|---|---|---|\n");
  for (DetectorKind kind : {DetectorKind::kDataDriven, DetectorKind::kParticleFilter}) {
    DetectorConfig c;
    c.kind = kind;
    const HealthyStats h = healthy_stats(c, series, c.baseline_size + c.window_size - 1 + 300, 1);
    const StepStats s = step_stats(c, series, 0.1, 100000);
    const GrowthStats g = growth_stats(c, series, 200000);
    std::printf("| %s | %.4f (%zu decisions) | %.3f | %.3f / %.3f / %.1f, %zu, %zu | %.3f / %.3f / %.4f |\n",
                std::string(to_string(kind)).c_str(), h.per_decision_type1, h.decisions,
                h.per_series_false_alarm, s.false_alarm_before_change, s.missed, s.mean_delay,
                s.p95_delay, s.max_delay, g.early, g.missed_by_0_2, g.mean_wf_at_detection);
  }
  return 0;
}
