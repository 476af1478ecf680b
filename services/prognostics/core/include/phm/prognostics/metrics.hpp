// Prognostic performance metrics of paper §6.2 (Saxena et al. 2008): relative accuracy (Eq. 26), cumulative
// relative accuracy (Eq. 27, weights w_i = λ_i), the α-λ test, the prognostic horizon, and the coverage of
// the 5–95 % interval. Library used by the evaluation; pure functions of predictions and ground truth.
//
// Conventions:
//  * Ground truth: t_D is the first prediction time (detection), t_EOL the true end of life; the true RUL at
//    time t is RUL*(t) = t_EOL − t (Eq. 25), and λ(t) = (t − t_D) / (t_EOL − t_D).
//  * RA is normalised by the TRUE RUL at the prediction time, RA = 1 − |RUL* − RUL| / RUL* (Eq. 26), not by
//    the time of event.
//  * Point metrics use the median (rul_p50_h). Only valid predictions with t_D ≤ t < t_EOL enter a metric;
//    invalid ones are counted apart (`skipped_invalid`) so that they cannot silently improve a score.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace phm::prognostics {

struct RulPrediction {
  double t_h = 0.0;  // prediction time t_p
  double rul_p05_h = 0.0;
  double rul_p50_h = 0.0;
  double rul_p95_h = 0.0;
  bool valid = true;
};

struct GroundTruth {
  double t_detect_h = 0.0;                                                          // t_D
  double t_eol_h = 0.0;                                                             // t_EOL > t_D
  [[nodiscard]] double rul_at(double t_h) const noexcept { return t_eol_h - t_h; }  // Eq. 25
  [[nodiscard]] double lambda_at(double t_h) const noexcept { return (t_h - t_detect_h) / (t_eol_h - t_detect_h); }
  [[nodiscard]] double time_at_lambda(double lambda) const noexcept {
    return t_detect_h + lambda * (t_eol_h - t_detect_h);
  }
};

// Eq. 26. NaN when rul_true_h ≤ 0 or either argument is not finite (RA is undefined there).
[[nodiscard]] double relative_accuracy(double rul_true_h, double rul_pred_h) noexcept;

// Eq. 27 for given RA_i and weights w_i. NaN if the sizes differ, Σw ≤ 0 or any term is not finite.
[[nodiscard]] double cumulative_relative_accuracy(std::span<const double> ra, std::span<const double> weights) noexcept;

struct AccuracyPoint {
  double t_h = 0.0;
  double lambda = 0.0;
  double rul_true_h = 0.0;
  double rul_pred_h = 0.0;  // p50
  double ra = 0.0;          // Eq. 26
};
struct AccuracySeries {
  std::vector<AccuracyPoint> points;  // valid predictions with t_D ≤ t < t_EOL, in input order
  std::size_t skipped_invalid = 0;
  double mean_ra = 0.0;  // NaN when empty
  double cra = 0.0;      // Eq. 27 with w_i = λ_i; NaN when Σλ = 0
};
[[nodiscard]] AccuracySeries accuracy_series(std::span<const RulPrediction> predictions, const GroundTruth& truth);

// α-λ test at one λ: the latest valid prediction made at or before t_λ = t_D + λ (t_EOL − t_D) (and at or
// after t_D) must satisfy (1 − α) RUL* ≤ RUL_p50 ≤ (1 + α) RUL*, with RUL* the true RUL at that prediction's
// own time.
struct AlphaLambdaPoint {
  double lambda = 0.0;
  double t_lambda_h = 0.0;
  bool has_prediction = false;
  double prediction_t_h = 0.0;
  double rul_true_h = 0.0;
  double rul_pred_h = 0.0;
  double lower_h = 0.0;
  double upper_h = 0.0;
  bool inside = false;
};
[[nodiscard]] AlphaLambdaPoint alpha_lambda(std::span<const RulPrediction> predictions, const GroundTruth& truth,
                                            double alpha, double lambda);

// Prognostic horizon (Saxena et al.): PH = t_EOL − t_i, t_i the first prediction time from which ALL later
// valid predictions (t < t_EOL) stay within the α-bounds. Band: kAlphaTimesEol is Saxena's constant band
// RUL* ± α·t_EOL (t_EOL measured from the time origin of the series); kAlphaTimesTrueRul is the shrinking
// cone RUL* ± α·RUL* of the α-λ test.
enum class HorizonBand { kAlphaTimesEol, kAlphaTimesTrueRul };
struct PrognosticHorizon {
  bool reached = false;    // false when the last valid prediction is outside (or there is none)
  double t_h = 0.0;        // t_i
  double horizon_h = 0.0;  // t_EOL − t_i (0 when not reached)
};
[[nodiscard]] PrognosticHorizon prognostic_horizon(std::span<const RulPrediction> predictions, const GroundTruth& truth,
                                                   double alpha, HorizonBand band = HorizonBand::kAlphaTimesEol);

// Coverage of the 5–95 % interval: fraction of valid predictions (t_D ≤ t < t_EOL) with
// rul_p05_h ≤ RUL* ≤ rul_p95_h. A calibrated 90 % interval gives about 0.9.
struct IntervalCoverage {
  std::size_t inside = 0;
  std::size_t total = 0;
  std::size_t skipped_invalid = 0;
  double fraction = 0.0;  // NaN when total = 0
};
[[nodiscard]] IntervalCoverage interval_coverage(std::span<const RulPrediction> predictions, const GroundTruth& truth);

}  // namespace phm::prognostics
