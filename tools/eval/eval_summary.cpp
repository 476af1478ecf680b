// eval_summary.cpp: see eval_summary.hpp.
#include "eval_summary.hpp"

#include <cmath>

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

LifeMetrics life_metrics(const LifeResult& life, std::size_t c, const SummaryOptions& o) {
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
  for (const RulRecord& r : out.rul) m.rul.push_back(prognostics::RulPrediction{r.flight_hours, r.p05, r.p50, r.p95, r.valid});
  m.predictions = m.rul.size();
  if (m.rul.empty()) return m;
  m.t_detect_h = m.rul.front().t_h;
  if (!std::isfinite(life.t_eol_h) || !(life.t_eol_h > m.t_detect_h)) return m;
  const prognostics::GroundTruth truth{m.t_detect_h, life.t_eol_h};
  const prognostics::AccuracySeries acc = prognostics::accuracy_series(m.rul, truth);
  m.invalid = acc.skipped_invalid;
  if (acc.points.empty()) return m;
  m.scored = true;
  m.mean_ra = acc.mean_ra;
  m.cra = acc.cra;
  for (const prognostics::AccuracyPoint& p : acc.points) {
    ++m.in_scope;
    if (prognostics::alpha_lambda(m.rul, truth, o.alpha, p.lambda).inside) ++m.inside_cone;
  }
  m.alpha_lambda_05 = prognostics::alpha_lambda(m.rul, truth, o.alpha, 0.5).inside;
  {
    std::vector<double> ras;
    for (int k = 1; k <= 9; ++k) {
      const prognostics::AlphaLambdaPoint pt = prognostics::alpha_lambda(m.rul, truth, o.alpha, 0.1 * k);
      if (pt.has_prediction) ras.push_back(prognostics::relative_accuracy(pt.rul_true_h, pt.rul_pred_h));
    }
    m.mean_ra_lambda_grid = finite_mean(ras);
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
  std::vector<double> wf_det, h_det, ra, ra_grid, cra, ph, phc, phrel;
  std::size_t cone_in = 0, cone_n = 0, al05 = 0, cov_in = 0, cov_n = 0;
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
    LifeMetrics m = life_metrics(life, c, o);
    if (m.scored) {
      ++s.scored_lives;
      ra.push_back(m.mean_ra);
      ra_grid.push_back(m.mean_ra_lambda_grid);
      cra.push_back(m.cra);
      cone_in += m.inside_cone;
      cone_n += m.in_scope;
      al05 += m.alpha_lambda_05 ? 1 : 0;
      ph.push_back(m.ph_h);
      phc.push_back(m.ph_cone_h);
      phrel.push_back(m.ph_cone_h / (m.t_eol_h - m.t_detect_h));
      cov_in += m.covered;
      cov_n += m.covered_total;
    }
    s.predictions += m.predictions;
    s.invalid_predictions += m.invalid;
    s.per_life.push_back(std::move(m));
  }
  const std::size_t series = s.faulty_series + s.healthy_series;
  if (series > 0) s.type1_rate = static_cast<double>(s.false_early + s.healthy_false) / static_cast<double>(series);
  if (s.faulty_series > 0) s.type2_rate = static_cast<double>(s.missed_none + s.late) / static_cast<double>(s.faulty_series);
  if (s.healthy_decisions > 0) {
    s.healthy_per_decision_type1 = static_cast<double>(s.healthy_decisions_alarm) / static_cast<double>(s.healthy_decisions);
  }
  s.mean_wf_at_detection = finite_mean(wf_det);
  s.mean_hours_at_detection = finite_mean(h_det);
  s.mean_ra = finite_mean(ra);
  s.mean_ra_lambda_grid = finite_mean(ra_grid);
  s.mean_cra = finite_mean(cra);
  if (cone_n > 0) s.alpha_lambda_fraction = static_cast<double>(cone_in) / static_cast<double>(cone_n);
  if (s.scored_lives > 0) s.alpha_lambda_05_fraction = static_cast<double>(al05) / static_cast<double>(s.scored_lives);
  s.mean_ph_h = finite_mean(ph);
  s.mean_ph_cone_h = finite_mean(phc);
  s.mean_ph_relative = finite_mean(phrel);
  if (cov_n > 0) s.coverage = static_cast<double>(cov_in) / static_cast<double>(cov_n);
  return s;
}

}  // namespace phm::eval
