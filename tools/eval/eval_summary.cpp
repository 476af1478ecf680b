// eval_summary.cpp: see eval_summary.hpp.
#include "eval_summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace phm::eval {

double finite_mean(const std::vector<double>& v) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n == 0 ? kNaN : s / static_cast<double>(n);
}

DetectionClass classify_detection(bool faulty, bool detected, double wf, const SummaryOptions& o) {
  if (!detected) return DetectionClass::kNone;
  if (!faulty) return DetectionClass::kHealthyFalse;
  if (wf < o.wf_onset) return DetectionClass::kFalseEarly;
  if (wf > o.wf_missed) return DetectionClass::kLate;
  return DetectionClass::kTimely;
}

namespace {

// Running least-squares line y = a + b x over the points added so far.
struct RunningLine {
  double n = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  void add(double x, double y) {
    n += 1.0;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  // The slope, or nullopt with fewer than two points or no spread in x (relative to `scale`²).
  [[nodiscard]] std::optional<double> slope(double scale = 0.0) const {
    const double var = sxx - sx * sx / n;
    if (!(n >= 2.0 && var > scale)) return std::nullopt;
    return (sxy - sx * sy / n) / var;
  }
};

}  // namespace

std::vector<prognostics::RulPrediction> exact_state_reference(const LifeResult& life, int faulty,
                                                              const std::vector<prognostics::RulPrediction>& at,
                                                              double eol_fault_ratio) {
  std::vector<prognostics::RulPrediction> out;
  out.reserve(at.size());
  const double y_eol = std::log(eol_fault_ratio);
  // Running sums of the least-squares line through (t, ln W_f); t is centred on the first check for
  // conditioning.
  RunningLine line;
  double y_last = kNaN, t0 = kNaN;
  std::size_t next = 0;
  double t_prev = -std::numeric_limits<double>::infinity();
  for (const prognostics::RulPrediction& p : at) {
    prognostics::RulPrediction r{p.t_h, kNaN, kNaN, kNaN, false};
    if (p.t_h < t_prev) {  // the sums only move forward: out of order is not a prediction series
      out.push_back(r);
      continue;
    }
    t_prev = p.t_h;
    for (; next < life.tests.size() && life.tests[next].flight_hours <= p.t_h; ++next) {
      const TestRecord& t = life.tests[next];
      const double w = t.wf_true[static_cast<std::size_t>(faulty)];
      if (!(w > 0.0) || !std::isfinite(t.flight_hours)) continue;
      if (std::isnan(t0)) t0 = t.flight_hours;
      y_last = std::log(w);
      line.add(t.flight_hours - t0, y_last);
    }
    if (const std::optional<double> gamma = line.slope()) {  // Eq. 7: the mean growth rate so far, 1/h
      if (*gamma > 0.0) {
        const double rul = std::max(0.0, (y_eol - y_last) / *gamma);
        r = prognostics::RulPrediction{p.t_h, rul, rul, rul, true};
      }
    }
    out.push_back(r);
  }
  return out;
}

std::vector<prognostics::RulPrediction> exposure_state_reference(const LifeResult& life, int faulty,
                                                                 const std::vector<prognostics::RulPrediction>& at,
                                                                 double eol_fault_ratio,
                                                                 const prognostics::ExposureConfig& exposure,
                                                                 const prognostics::FutureExposure& future) {
  std::vector<prognostics::RulPrediction> out;
  out.reserve(at.size());
  const double y_eol = std::log(eol_fault_ratio);
  plant::ExposureClock clock;
  clock.winding_temp_c = exposure.initial_winding_temp_c;
  RunningLine line;
  double y_last = kNaN;
  std::size_t next = 0;
  double t_prev = -std::numeric_limits<double>::infinity();
  std::vector<double> hours(future.paths());
  for (const prognostics::RulPrediction& p : at) {
    prognostics::RulPrediction r{p.t_h, kNaN, kNaN, kNaN, false};
    if (p.t_h < t_prev) {
      out.push_back(r);
      continue;
    }
    t_prev = p.t_h;
    for (; next < life.tests.size() && life.tests[next].flight_hours <= p.t_h; ++next) {
      const TestRecord& t = life.tests[next];
      clock.apply_missions(exposure.params, exposure.law, t.segments);
      const double w = t.wf_true[static_cast<std::size_t>(faulty)];
      if (!(w > 0.0) || !std::isfinite(t.flight_hours)) continue;
      y_last = std::log(w);
      line.add(clock.exposure_h, y_last);
    }
    if (const std::optional<double> rate = line.slope(1e-12 * std::max(1.0, line.sxx))) {  // ln W_f per exposure hour
      if (*rate > 0.0) {
        const double need = std::max(0.0, (y_eol - y_last) / *rate);
        for (std::size_t k = 0; k < hours.size(); ++k) hours[k] = future.hours_to(k, need);
        std::sort(hours.begin(), hours.end());
        auto q = [&](double f) {
          const std::size_t i = static_cast<std::size_t>(std::ceil(f * static_cast<double>(hours.size()))) - 1;
          return hours[std::min(i, hours.size() - 1)];
        };
        r = prognostics::RulPrediction{p.t_h, q(0.05), q(0.5), q(0.95), true};
      }
    }
    out.push_back(r);
  }
  return out;
}

AccuracyFigures accuracy_figures(const std::vector<prognostics::RulPrediction>& rul,
                                 const prognostics::GroundTruth& truth, double alpha) {
  AccuracyFigures f;
  const prognostics::AccuracySeries acc = prognostics::accuracy_series(rul, truth);
  f.skipped_invalid = acc.skipped_invalid;
  if (acc.points.empty()) return f;
  f.mean_ra = acc.mean_ra;
  f.cra = acc.cra;
  for (const prognostics::AccuracyPoint& p : acc.points) {
    ++f.in_scope;
    if (prognostics::alpha_lambda(rul, truth, alpha, p.lambda).inside) ++f.inside_cone;
  }
  std::vector<double> ras;
  for (int k = 1; k <= 9; ++k) {
    const prognostics::AlphaLambdaPoint pt = prognostics::alpha_lambda(rul, truth, alpha, 0.1 * k);
    if (pt.has_prediction) ras.push_back(prognostics::relative_accuracy(pt.rul_true_h, pt.rul_pred_h));
  }
  f.mean_ra_lambda_grid = finite_mean(ras);
  return f;
}

LifeMetrics life_metrics(const LifeResult& life, std::size_t c, const SummaryOptions& o,
                         const ExposureReferenceModel* xref) {
  LifeMetrics m;
  m.dataset = life.dataset;
  m.t_eol_h = life.t_eol_h;
  int faulty = -1;
  for (int a = 0; a < 2; ++a) {
    if (life.winding_fault[a]) {
      faulty = a;
      break;
    }
  }
  if (faulty < 0) return m;
  const ActuatorOutputs& out = life.outputs[c][faulty];
  m.wf_at_detection = out.wf_at_detection;
  m.detection = classify_detection(true, out.detection_test.has_value(), out.wf_at_detection, o);
  for (const RulRecord& r : out.rul)
    m.rul.push_back(prognostics::RulPrediction{r.flight_hours, r.p05, r.p50, r.p95, r.valid});
  m.predictions = m.rul.size();
  if (m.rul.empty()) return m;
  m.t_detect_h = m.rul.front().t_h;
  if (!std::isfinite(life.t_eol_h) || !(life.t_eol_h > m.t_detect_h)) return m;
  const prognostics::GroundTruth truth{m.t_detect_h, life.t_eol_h};
  m.accuracy = accuracy_figures(m.rul, truth, o.alpha);
  if (m.accuracy.in_scope == 0) return m;
  m.scored = true;
  m.alpha_lambda_05 = prognostics::alpha_lambda(m.rul, truth, o.alpha, 0.5).inside;
  // The reference predicts at the system's own valid times, so both are scored at the same λ.
  std::vector<prognostics::RulPrediction> times;
  for (const prognostics::RulPrediction& p : m.rul) {
    if (p.valid) times.push_back(p);
  }
  m.reference = accuracy_figures(exact_state_reference(life, faulty, times, o.eol_fault_ratio), truth, o.alpha);
  if (xref && xref->future) {
    const auto x = exposure_state_reference(life, faulty, times, o.eol_fault_ratio, xref->config, *xref->future);
    m.exposure_reference = accuracy_figures(x, truth, o.alpha);
    const auto xc = prognostics::interval_coverage(x, truth);
    m.exposure_reference_covered = xc.inside;
    m.exposure_reference_total = xc.total;
  }
  const auto ph = prognostics::prognostic_horizon(m.rul, truth, o.alpha, prognostics::HorizonBand::kAlphaTimesEol);
  const auto phc = prognostics::prognostic_horizon(m.rul, truth, o.alpha, prognostics::HorizonBand::kAlphaTimesTrueRul);
  m.ph_reached = ph.reached;
  m.ph_h = ph.horizon_h;
  m.ph_cone_reached = phc.reached;
  m.ph_cone_h = phc.horizon_h;
  const auto cov = prognostics::interval_coverage(m.rul, truth);
  m.covered = cov.inside;
  m.covered_total = cov.total;
  return m;
}

ConfigSummary summarize(const std::vector<LifeResult>& lives, std::size_t c, const Configuration& config,
                        const SummaryOptions& o) {
  ConfigSummary s;
  s.name = config.name();
  s.feature = config.feature;
  s.detector = config.detector;
  s.lives = lives.size();
  // Per-life accuracy figures, averaged over the scored lives (the α-λ cone pooled over predictions).
  struct Means {
    std::vector<double> ra, grid, cra;
    std::size_t cone_in = 0, cone_n = 0;
    void add(const AccuracyFigures& f) {
      ra.push_back(f.mean_ra);
      grid.push_back(f.mean_ra_lambda_grid);
      cra.push_back(f.cra);
      cone_in += f.inside_cone;
      cone_n += f.in_scope;
    }
    double cone() const { return cone_n > 0 ? static_cast<double>(cone_in) / static_cast<double>(cone_n) : kNaN; }
  } ours, ref, xr;
  // The exposure-state reference: the configuration's nominal model, the futures of its climatology.
  ExposureReferenceModel xref{config.prognostics.exposure, config.prognostics.future};
  if (!xref.future) xref.future = std::make_shared<const prognostics::FutureExposure>(xref.config);
  std::size_t xcov_in = 0, xcov_n = 0;
  std::vector<double> wf_det, h_det, ph, phc, phrel;
  std::size_t al05 = 0, cov_in = 0, cov_n = 0;
  const std::size_t baseline = config.anomaly.detector.baseline_size;
  const double level = config.anomaly.detector.confidence_level;
  for (const LifeResult& life : lives) {
    for (int a = 0; a < 2; ++a) {
      const ActuatorOutputs& out = life.outputs.at(c)[a];
      const bool faulty = life.winding_fault[a];
      const DetectionClass k = classify_detection(faulty, out.detection_test.has_value(), out.wf_at_detection, o);
      if (faulty) {
        ++s.faulty_series;
        switch (k) {
          case DetectionClass::kNone: ++s.missed_none; break;
          case DetectionClass::kFalseEarly: ++s.false_early; break;
          case DetectionClass::kLate: ++s.late; break;
          case DetectionClass::kTimely: ++s.timely; break;
          case DetectionClass::kHealthyFalse: break;
        }
        if (k == DetectionClass::kTimely || k == DetectionClass::kLate) {
          wf_det.push_back(out.wf_at_detection);
          h_det.push_back(out.detection_h);
        }
      } else {
        ++s.healthy_series;
        if (k == DetectionClass::kHealthyFalse) ++s.healthy_false;
        for (std::size_t i = baseline; i < out.anomaly.size(); ++i) {
          ++s.healthy_decisions;
          if (out.anomaly[i].confidence >= level) ++s.healthy_decisions_alarm;
        }
      }
    }
    LifeMetrics m = life_metrics(life, c, o, &xref);
    if (m.scored) {
      ++s.scored_lives;
      ours.add(m.accuracy);
      ref.add(m.reference);
      xr.add(m.exposure_reference);
      xcov_in += m.exposure_reference_covered;
      xcov_n += m.exposure_reference_total;
      al05 += m.alpha_lambda_05 ? 1 : 0;
      ph.push_back(m.ph_h);
      phc.push_back(m.ph_cone_h);
      phrel.push_back(m.ph_cone_h / (m.t_eol_h - m.t_detect_h));
      cov_in += m.covered;
      cov_n += m.covered_total;
    }
    s.predictions += m.predictions;
    s.invalid_predictions += m.accuracy.skipped_invalid;
    s.per_life.push_back(std::move(m));
  }
  const std::size_t series = s.faulty_series + s.healthy_series;
  if (series > 0) s.type1_rate = static_cast<double>(s.false_early + s.healthy_false) / static_cast<double>(series);
  if (s.faulty_series > 0)
    s.type2_rate = static_cast<double>(s.missed_none + s.late) / static_cast<double>(s.faulty_series);
  if (s.healthy_decisions > 0) {
    s.healthy_per_decision_type1 = static_cast<double>(s.healthy_decisions_alarm) /
                                   static_cast<double>(s.healthy_decisions);
  }
  s.mean_wf_at_detection = finite_mean(wf_det);
  s.mean_hours_at_detection = finite_mean(h_det);
  s.mean_ra = finite_mean(ours.ra);
  s.mean_ra_lambda_grid = finite_mean(ours.grid);
  s.mean_cra = finite_mean(ours.cra);
  s.alpha_lambda_fraction = ours.cone();
  if (s.scored_lives > 0) s.alpha_lambda_05_fraction = static_cast<double>(al05) / static_cast<double>(s.scored_lives);
  s.mean_ph_h = finite_mean(ph);
  s.mean_ph_cone_h = finite_mean(phc);
  s.mean_ph_relative = finite_mean(phrel);
  if (cov_n > 0) s.coverage = static_cast<double>(cov_in) / static_cast<double>(cov_n);
  s.reference_mean_ra = finite_mean(ref.ra);
  s.reference_mean_ra_lambda_grid = finite_mean(ref.grid);
  s.reference_mean_cra = finite_mean(ref.cra);
  s.reference_alpha_lambda_fraction = ref.cone();
  s.xref_mean_ra = finite_mean(xr.ra);
  s.xref_mean_ra_lambda_grid = finite_mean(xr.grid);
  s.xref_mean_cra = finite_mean(xr.cra);
  s.xref_alpha_lambda_fraction = xr.cone();
  s.xref_coverage = xcov_n > 0 ? static_cast<double>(xcov_in) / static_cast<double>(xcov_n) : kNaN;
  return s;
}

}  // namespace phm::eval
