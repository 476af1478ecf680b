// error_rates.hpp: type I / type II error rates and detection delays of a detector configuration over
// seeded synthetic series (synthetic.hpp). Shared by the tests, which assert on them, and by the
// anomaly_error_rates tool, which prints them for docs/services/anomaly.md.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "phm/anomaly/detector_factory.hpp"
#include "synthetic.hpp"

namespace phm::anomaly::test {

struct HealthyStats {
  double per_decision_type1 = 0.0;      // fraction of decisions with confidence >= level
  double per_series_false_alarm = 0.0;  // fraction of series that latched a detection
  std::size_t decisions = 0;
};

struct StepStats {
  double false_alarm_before_change = 0.0;  // fraction of series detected before the step
  double missed = 0.0;                     // fraction never detected after the step
  double mean_delay = 0.0;                 // samples from the step to the detection (detected ones)
  std::size_t p95_delay = 0;
  std::size_t max_delay = 0;
};

struct GrowthStats {
  double early = 0.0;                 // detected while W_f < 0.01 (a 0.3 A shift, below the noise): false
  double missed_by_0_2 = 0.0;         // type II: not detected before W_f reached 0.2
  double mean_wf_at_detection = 0.0;  // over the timely detections (paper §5.2: 12.71 %, §5.3: 10.48 %)
};

inline std::unique_ptr<Detector> detector_for(DetectorConfig c, std::uint64_t k) {
  c.seed = 1000 + k;
  auto d = make_detector(c);
  if (!d) {  // the configurations used here are valid; a failure is a bug in the caller
    std::fprintf(stderr, "invalid detector configuration: %s\n", d.error.c_str());
    std::abort();
  }
  return std::move(*d.value);
}

inline HealthyStats healthy_stats(const DetectorConfig& c, std::size_t series, std::size_t length, std::uint64_t seed0,
                                  SeriesSpec spec = {}) {
  HealthyStats s;
  std::size_t flagged = 0, alarmed = 0;
  spec.shape = FaultShape::kNone;
  spec.length = length;
  const std::size_t first_decision = c.baseline_size + c.window_size - 1;
  for (std::size_t k = 0; k < series; ++k) {
    const Series x = make_series(spec, seed0 + k);
    auto d = detector_for(c, k);
    AnomalyResult r;
    for (std::size_t i = 0; i < x.feature.size(); ++i) {
      r = d->observe(x.feature[i], x.flight_hours[i]);
      if (i >= first_decision) {
        ++s.decisions;
        flagged += r.confidence >= c.confidence_level ? 1 : 0;
      }
    }
    alarmed += r.detected ? 1 : 0;
  }
  s.per_decision_type1 = static_cast<double>(flagged) / static_cast<double>(s.decisions);
  s.per_series_false_alarm = static_cast<double>(alarmed) / static_cast<double>(series);
  return s;
}

inline StepStats step_stats(const DetectorConfig& c, std::size_t series, double step_fault_ratio, std::uint64_t seed0,
                            SeriesSpec spec = {}) {
  StepStats s;
  spec.shape = FaultShape::kStep;
  spec.step_fault_ratio = step_fault_ratio;
  spec.change_index = c.baseline_size + 100;
  spec.length = spec.change_index + 200;
  std::vector<std::size_t> delays;
  std::size_t early = 0, missed = 0;
  for (std::size_t k = 0; k < series; ++k) {
    const Series x = make_series(spec, seed0 + k);
    auto d = detector_for(c, k);
    std::size_t at = x.feature.size();
    for (std::size_t i = 0; i < x.feature.size() && at == x.feature.size(); ++i) {
      if (d->observe(x.feature[i], x.flight_hours[i]).detected) at = i;
    }
    if (at < spec.change_index) {
      ++early;
    } else if (at == x.feature.size()) {
      ++missed;
    } else {
      delays.push_back(at - spec.change_index);
    }
  }
  s.false_alarm_before_change = static_cast<double>(early) / static_cast<double>(series);
  s.missed = static_cast<double>(missed) / static_cast<double>(series);
  if (!delays.empty()) {
    std::sort(delays.begin(), delays.end());
    double sum = 0.0;
    for (std::size_t v : delays) sum += static_cast<double>(v);
    s.mean_delay = sum / static_cast<double>(delays.size());
    s.p95_delay = delays[(delays.size() * 95) / 100 == delays.size() ? delays.size() - 1 : (delays.size() * 95) / 100];
    s.max_delay = delays.back();
  }
  return s;
}

inline GrowthStats growth_stats(const DetectorConfig& c, std::size_t series, std::uint64_t seed0,
                                SeriesSpec spec = {}) {
  GrowthStats s;
  spec.shape = FaultShape::kExponential;
  spec.change_index = c.baseline_size;
  spec.length = spec.change_index + 600;
  std::size_t early = 0, missed = 0, timely = 0;
  double wf_sum = 0.0;
  for (std::size_t k = 0; k < series; ++k) {
    spec.growth_per_sample = 0.01 + 0.02 * Rng(seed0 + 7777 + k).uniform();  // slow to fast faults
    const Series x = make_series(spec, seed0 + k);
    auto d = detector_for(c, k);
    double wf_at = -1.0;
    for (std::size_t i = 0; i < x.feature.size() && wf_at < 0.0; ++i) {
      if (d->observe(x.feature[i], x.flight_hours[i]).detected) wf_at = x.fault_ratio[i];
    }
    if (wf_at >= 0.0 && wf_at < 0.01) {
      ++early;
    } else if (wf_at < 0.0 || wf_at >= 0.2) {
      ++missed;
    } else {
      ++timely;
      wf_sum += wf_at;
    }
  }
  s.early = static_cast<double>(early) / static_cast<double>(series);
  s.missed_by_0_2 = static_cast<double>(missed) / static_cast<double>(series);
  s.mean_wf_at_detection = timely > 0 ? wf_sum / static_cast<double>(timely) : 0.0;
  return s;
}

}  // namespace phm::anomaly::test
