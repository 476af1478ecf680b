// eval_summary.hpp: the figures of one configuration over the lives (definitions in docs/eval.md).
//
// Series: every actuator of every life. A *faulty* series grows a turn-to-turn short (the scenario's
// fault_phase); a *healthy* series has sound windings (its magnets may be degraded, §7).
//  * false detection (type I event): a detection on a healthy series, or on a faulty one while its true
//    W_f < wf_onset (0.01: a shift far inside the §4.1 spread, docs/services/anomaly.md "early");
//  * type I rate = false detections / all series (faulty + healthy);
//  * missed (type II event): a faulty series with no detection at all, or one first declared at a true
//    W_f > wf_missed (0.2); type II rate = missed / faulty series. An early (false) detection is type I only;
//  * mean fault ratio at detection: mean true W_f at the first detection over the faulty series detected
//    at W_f >= wf_onset (late ones included);
//  * per-decision type I: decisions of healthy series from index baseline_size on with confidence >= level.
// Prognosis, per faulty life whose true end of life (W_f = 0.6) was reached and whose prognosis started:
// t_D = first prediction time, t_EOL the true crossing; the prognostics metrics library
// (services/prognostics/core metrics.hpp) gives RA (Eq. 26), CRA (Eq. 27, w = λ), α-λ, horizon, coverage.
#pragma once

#include "eval_pipeline.hpp"
#include "phm/prognostics/exposure_prognoser.hpp"
#include "phm/prognostics/metrics.hpp"

#include <memory>

#include <string>
#include <vector>

namespace phm::eval {

struct SummaryOptions {
  double wf_onset = 0.01;
  double wf_missed = 0.2;
  double alpha = 0.2;
  double eol_fault_ratio = 0.6;  // the end of life of the reference predictor (PipelineOptions::eol_fault_ratio)
};

// The exact-state reference (docs/eval.md "Exact-state reference"): what a predictor that saw the true
// fault ratio at every check, without a feature and without noise, would have predicted at the same times.
// At each time t of `at`, ln W_f of the faulty actuator's checks up to t is fitted by least squares with
// Eq. 7's line ln W_f = ln W_f,0 + γ̄ t (γ̄ the mean growth rate so far), and the prediction starts from
// the latest true value: RUL = (ln W_eol − ln W_f(t)) / γ̄. It is a point prediction (p05 = p50 = p95);
// invalid where no check precedes t or γ̄ ≤ 0. Its error is the part of the RUL that no feature can
// reveal: the growth rate of the flights still to come (Eq. 7 with §5.1's random temperatures).
std::vector<prognostics::RulPrediction> exact_state_reference(const LifeResult& life, int faulty,
                                                              const std::vector<prognostics::RulPrediction>& at,
                                                              double eol_fault_ratio);

// The exposure-state reference (docs/eval.md "Exposure-state reference"): a predictor that saw the true
// fault ratio at every check and the flown exposure (the configuration's nominal thermal model and α over
// the recorded segments), and predicts through the climatology's futures. At each time t of `at`, ln W_f
// of the checks up to t is fitted by least squares against the exposure (ln W_f = ln W_f,0 + r·E), the
// exposure still needed is ΔE = (ln W_eol − ln W_f(t)) / r, and RUL_q are the 5/50/95 % points of the
// flight hours the K futures take to accumulate ΔE. Its error is what the future weather alone costs
// (with a nominal α equal to the simulator's, ln W_f is a line in E).
std::vector<prognostics::RulPrediction> exposure_state_reference(const LifeResult& life, int faulty,
                                                                 const std::vector<prognostics::RulPrediction>& at,
                                                                 double eol_fault_ratio,
                                                                 const prognostics::ExposureConfig& exposure,
                                                                 const prognostics::FutureExposure& future);

// The accuracy figures of one series of predictions against the truth.
struct AccuracyFigures {
  double mean_ra = kNaN, cra = kNaN;
  // Saxena's RA at t_λ: the mean over λ = 0.1, 0.2, …, 0.9 of Eq. 26 for the latest valid prediction at or
  // before t_λ (the α-λ points). Unlike mean_ra (every prediction) it is not dominated by the last hours,
  // where RUL* → 0 makes Eq. 26 unbounded below for any absolute error.
  double mean_ra_lambda_grid = kNaN;
  std::size_t inside_cone = 0, in_scope = 0;  // α-λ cone at every valid prediction's own λ
  std::size_t skipped_invalid = 0;            // invalid predictions with t_D ≤ t < t_EOL, not scored
};
AccuracyFigures accuracy_figures(const std::vector<prognostics::RulPrediction>& rul,
                                 const prognostics::GroundTruth& truth, double alpha);

enum class DetectionClass { kNone, kFalseEarly, kTimely, kLate, kHealthyFalse };
// Classification of one series' first detection (wf: true W_f at it; NaN when none).
DetectionClass classify_detection(bool faulty, bool detected, double wf, const SummaryOptions& o);

struct LifeMetrics {
  std::string dataset;
  double t_eol_h = kNaN;
  double t_detect_h = kNaN;  // first prediction time (t_D)
  double wf_at_detection = kNaN;
  DetectionClass detection = DetectionClass::kNone;
  bool scored = false;  // prognosis metrics computed
  std::size_t predictions = 0;
  AccuracyFigures accuracy;  // of `rul`
  bool alpha_lambda_05 = false;
  double ph_h = 0.0, ph_cone_h = 0.0;
  bool ph_reached = false, ph_cone_reached = false;
  std::size_t covered = 0, covered_total = 0;
  std::vector<prognostics::RulPrediction> rul;  // the faulty actuator's predictions
  AccuracyFigures reference;                    // exact_state_reference at the valid times of `rul`
  AccuracyFigures exposure_reference;           // exposure_state_reference at the same times
  std::size_t exposure_reference_covered = 0, exposure_reference_total = 0;
};

// What the exposure-state reference needs: the nominal model and the futures (built once per summary).
struct ExposureReferenceModel {
  prognostics::ExposureConfig config;
  std::shared_ptr<const prognostics::FutureExposure> future;
};

struct ConfigSummary {
  std::string name, feature, detector;
  std::size_t lives = 0, faulty_series = 0, healthy_series = 0;
  std::size_t timely = 0, late = 0, missed_none = 0, false_early = 0, healthy_false = 0;
  double mean_wf_at_detection = kNaN;
  double mean_hours_at_detection = kNaN;
  double type1_rate = kNaN, type2_rate = kNaN;
  std::size_t healthy_decisions = 0, healthy_decisions_alarm = 0;
  double healthy_per_decision_type1 = kNaN;
  std::size_t scored_lives = 0, predictions = 0, invalid_predictions = 0;
  double mean_ra = kNaN, mean_cra = kNaN;
  double mean_ra_lambda_grid = kNaN;               // mean over scored lives of LifeMetrics::mean_ra_lambda_grid
  double alpha_lambda_fraction = kNaN;             // pooled over valid predictions in scope
  double alpha_lambda_05_fraction = kNaN;          // lives inside the cone at λ = 0.5
  double mean_ph_h = kNaN, mean_ph_cone_h = kNaN;  // over scored lives, 0 where not reached
  double mean_ph_relative = kNaN;                  // PH / (t_EOL − t_D)
  double coverage = kNaN;                          // pooled 5–95 % coverage
  // The exact-state reference at the same prediction times, same definitions.
  double reference_mean_ra = kNaN, reference_mean_cra = kNaN, reference_mean_ra_lambda_grid = kNaN;
  double reference_alpha_lambda_fraction = kNaN;
  // The exposure-state reference, same definitions, and its 5–95 % coverage.
  double xref_mean_ra = kNaN, xref_mean_cra = kNaN, xref_mean_ra_lambda_grid = kNaN;
  double xref_alpha_lambda_fraction = kNaN, xref_coverage = kNaN;
  std::vector<LifeMetrics> per_life;
};

// Metrics of one life's faulty actuator for configuration c.
// `xref`: also the exposure-state reference (nullptr: not computed).
LifeMetrics life_metrics(const LifeResult& life, std::size_t c, const SummaryOptions& o,
                         const ExposureReferenceModel* xref = nullptr);
ConfigSummary summarize(const std::vector<LifeResult>& lives, std::size_t c, const Configuration& config,
                        const SummaryOptions& o);

// Mean of the finite values (NaN when none).
double finite_mean(const std::vector<double>& v);

}  // namespace phm::eval
