// exposure.hpp: the thermal exposure of a winding's insulation, for the simulator's fault growth (Eq. 7)
// and for the prognoser that sees only what the aircraft reports (the flown segments).
//
// Over one flight segment the winding temperature follows Eq. 4 (closed form, thermal.hpp) with the
// segment's ambient, which varies linearly over the segment (§5.1), and the phase current that holds the
// segment's mean load. The segment is cut into `substeps` equal sub-segments; sub-segment k has the mean
// winding temperature T̄_k of the closed form and contributes
//
//     ΔE_k = Δt_k · e^{α (T̄_k − T_ref)}                       (Arrhenius-equivalent hours at T_ref)
//
// to the exposure E. Eq. 7 grows the fault ratio at γ = β e^{α T_w}, so with the same sub-segments
//
//     ln W_f(E) = ln W_f,0 + β e^{α T_ref} · E,
//
// a straight line in exposure whatever the weather: a hot week ages the insulation as much as many cold
// ones, and E counts it. The simulator walks the same sub-segments (`walk_segment`) with its true α and
// β; the prognoser uses a configured nominal α and learns the slope on-line.
#pragma once

#include "phm/plant_sim/params.hpp"
#include "phm/plant_sim/thermal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>

namespace phm::plant {

// The Arrhenius rule of the insulation: the ageing rate is proportional to e^{α T}.
struct ArrheniusLaw {
  double alpha_per_c = 0.06931471805599453;  // ln 2 / 10 °C: the rate doubles every 10 °C
  double reference_temp_c = 0.0;             // T_ref: one exposure hour = one hour at T_ref
  int substeps_per_segment = 12;             // sub-segments of a segment (ambient linear over it)
  [[nodiscard]] double factor(double winding_temp_c) const {
    return std::exp(alpha_per_c * (winding_temp_c - reference_temp_c));
  }
};

// One flight segment as the flight-control computer reports it (phm_test_command.segments).
struct FlightSegment {
  double duration_h = 0.0;
  double ambient_start_c = 0.0;
  double ambient_end_c = 0.0;
  double load_fraction = 0.0;  // mean actuator load, fraction of the nominal force
};

// A segment with the mission it belongs to, as the test command carries it.
struct ReportedSegment {
  double duration_h = 0.0;
  double ambient_start_c = 0.0;
  double ambient_end_c = 0.0;
  double load_fraction = 0.0;
  std::uint32_t mission = 0;
  [[nodiscard]] FlightSegment flight() const { return {duration_h, ambient_start_c, ambient_end_c, load_fraction}; }
};

// Why a reported segment is impossible, or nullptr: a negative, non-finite or over-24-h duration, a
// non-finite ambient or one beyond ±100 °C, a load outside [0, 1] (the fraction of the nominal force).
// The one rule of every reader of phm_test_command's segments (ema-sim, phm-prognostics).
[[nodiscard]] inline const char* segment_problem(const FlightSegment& s) {
  if (!std::isfinite(s.duration_h) || s.duration_h < 0.0) return "duration not finite or negative";
  if (s.duration_h > 24.0) return "duration over 24 h";
  if (!std::isfinite(s.ambient_start_c) || !std::isfinite(s.ambient_end_c)) return "ambient not finite";
  if (std::abs(s.ambient_start_c) > 100.0 || std::abs(s.ambient_end_c) > 100.0) return "ambient beyond ±100 °C";
  if (!std::isfinite(s.load_fraction) || s.load_fraction < 0.0 || s.load_fraction > 1.0) return "load not in [0, 1]";
  return nullptr;
}

struct SegmentExposure {
  double exposure_h = 0.0;            // Σ ΔE_k
  double mean_winding_temp_c = 0.0;   // mean of the sub-segments' mean temperatures
  double final_winding_temp_c = 0.0;  // the next segment's initial temperature
};

// Phase RMS current that holds `load_fraction` of the nominal force (thermal.hpp).
[[nodiscard]] inline double phase_current_rms_for_load(const PlantParams& params, double load_fraction) {
  return phase_current_rms_for_force(params, load_fraction * params.screw.nominal_force_n);
}

// Walks one segment's sub-segments from `winding_temp_c` (updated to the segment's final temperature),
// calling visit(dt_h, mean_winding_temp_c, arrhenius_factor) for each, in time order. Throws
// std::invalid_argument (thermal.hpp) for a negative duration, non-finite inputs or thermal runaway.
template <class Visit>
SegmentExposure walk_segment(const PlantParams& params, const ArrheniusLaw& law, const FlightSegment& seg,
                             double& winding_temp_c, Visit&& visit) {
  const double i_rms = phase_current_rms_for_load(params, seg.load_fraction);
  const int n = std::max(1, law.substeps_per_segment);
  const double dt_h = seg.duration_h / n;
  SegmentExposure out;
  double temp_sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) / n;
    const double ambient = seg.ambient_start_c + (seg.ambient_end_c - seg.ambient_start_c) * x;
    const SegmentThermalResult th = segment_winding_temperature(params, dt_h * 3600.0, ambient, i_rms, winding_temp_c);
    winding_temp_c = th.final_winding_temp_c;
    temp_sum += th.mean_winding_temp_c;
    const double f = law.factor(th.mean_winding_temp_c);
    out.exposure_h += dt_h * f;
    visit(dt_h, th.mean_winding_temp_c, f);
  }
  out.mean_winding_temp_c = temp_sum / n;
  out.final_winding_temp_c = winding_temp_c;
  return out;
}

// The exposure of one actuator as the segments of its checks arrive: each mission's segments once (a
// retried test, or the second test of a check, carries them again).
struct ExposureClock {
  double winding_temp_c = 20.0;  // Eq. 4 state
  double exposure_h = 0.0;       // E
  double operated_h = 0.0;       // flight hours of the segments applied
  std::optional<std::uint32_t> applied_through_mission;

  // Applies one segment.
  SegmentExposure apply(const PlantParams& params, const ArrheniusLaw& law, const FlightSegment& seg) {
    const SegmentExposure e = walk_segment(params, law, seg, winding_temp_c, [](double, double, double) {});
    exposure_h += e.exposure_h;
    operated_h += seg.duration_h;
    return e;
  }
  // Applies the segments of every mission not applied yet, each mission once (the rule of
  // ema_sim::apply_missions). Returns the segments applied.
  std::size_t apply_missions(const PlantParams& params, const ArrheniusLaw& law,
                             std::span<const ReportedSegment> segments) {
    std::size_t applied = 0;
    std::optional<std::uint32_t> newest = applied_through_mission;
    for (const ReportedSegment& s : segments) {
      if (applied_through_mission && s.mission <= *applied_through_mission) continue;
      apply(params, law, s.flight());
      ++applied;
      newest = newest ? std::max(*newest, s.mission) : s.mission;
    }
    applied_through_mission = newest;
    return applied;
  }
};

}  // namespace phm::plant
