// anomaly_error_rates: prints the measured type I / type II error rates and delays of both detectors on
// seeded synthetic series (docs/services/anomaly.md quotes its output). Deterministic: same numbers on
// every run.
// Usage: anomaly_error_rates [series=200]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "error_rates.hpp"

namespace {

using namespace phm::anomaly;
using namespace phm::anomaly::test;

void row(const char* label, const DetectorConfig& c, std::size_t series, const SeriesSpec& spec) {
  const HealthyStats h = healthy_stats(c, series, c.baseline_size + c.window_size - 1 + 300, 1, spec);
  const StepStats s = step_stats(c, series, 0.1, 100000, spec);
  const GrowthStats g = growth_stats(c, series, 200000, spec);
  std::printf("| %s | %s | %zu | %.2f | %.4f | %.3f | %.3f / %.3f / %.1f, %zu, %zu | %.3f / %.3f / %.4f |\n", label,
              std::string(to_string(c.kind)).c_str(), c.window_size, c.confidence_level, h.per_decision_type1,
              h.per_series_false_alarm, s.false_alarm_before_change, s.missed, s.mean_delay, s.p95_delay, s.max_delay,
              g.early, g.missed_by_0_2, g.mean_wf_at_detection);
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t series = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 200;
  std::printf("%zu seeded series per cell; 300 decisions per healthy series.\n\n", series);
  std::printf(
      "| data | detector | window | level | per-decision type I | per-series false alarm | step "
      "W_f 0.1: false alarm before / missed / delay mean, p95, max (samples) | growth: early "
      "(W_f < 0.01) / type II (missed by W_f 0.2) / mean W_f at detection |\n"
      "|---|---|---|---|---|---|---|---|\n");
  SeriesSpec iid;
  SeriesSpec seasonal;
  seasonal.seasonal_amplitude_a = 0.5;
  // The data follow 6 + 15 W_f + 50 W_f^2 A (half the placeholder's sensitivity at small W_f) while the
  // filter keeps the linear placeholder map: a mis-fitted Eq. 19.
  SeriesSpec mismatch;
  mismatch.map = phm::anomaly::CubicMap{0.0, 50.0, -115.0, 71.0};
  for (const auto& [label, spec] :
       {std::pair{"i.i.d. t5", iid}, std::pair{"seasonal 0.5 A", seasonal}, std::pair{"map mismatch", mismatch}}) {
    for (DetectorKind kind : {DetectorKind::kDataDriven, DetectorKind::kParticleFilter}) {
      DetectorConfig c;
      c.kind = kind;
      row(label, c, series, spec);
    }
  }
  // The data-driven trade-off between window length, level, false alarms and delay.
  for (std::size_t w : {10u, 20u, 30u, 50u, 100u}) {
    for (double level : {0.95, 0.99}) {
      DetectorConfig c;
      c.window_size = w;
      c.confidence_level = level;
      if (w == 50 && level == 0.95) continue;  // the default, above
      if (validate(c)) continue;
      row("i.i.d. t5", c, series, iid);
    }
  }
  return 0;
}
