// Metrics of paper §6.2; definitions in metrics.hpp.
#include "phm/prognostics/metrics.hpp"

#include <cmath>
#include <limits>

namespace phm::prognostics {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool in_scope(const RulPrediction& p, const GroundTruth& truth) {
  return p.t_h >= truth.t_detect_h && p.t_h < truth.t_eol_h;
}
}  // namespace

double relative_accuracy(double rul_true_h, double rul_pred_h) noexcept {
  if (!std::isfinite(rul_true_h) || !std::isfinite(rul_pred_h) || !(rul_true_h > 0.0)) return kNaN;
  return 1.0 - std::abs(rul_true_h - rul_pred_h) / rul_true_h;  // Eq. 26
}

double cumulative_relative_accuracy(std::span<const double> ra, std::span<const double> weights) noexcept {
  if (ra.size() != weights.size()) return kNaN;
  double sw = 0.0;
  double swra = 0.0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    if (!std::isfinite(ra[i]) || !std::isfinite(weights[i])) return kNaN;
    sw += weights[i];
    swra += weights[i] * ra[i];
  }
  if (!(sw > 0.0)) return kNaN;
  return swra / sw;  // Eq. 27
}

AccuracySeries accuracy_series(std::span<const RulPrediction> predictions, const GroundTruth& truth) {
  AccuracySeries out;
  std::vector<double> ra;
  std::vector<double> w;
  for (const RulPrediction& p : predictions) {
    if (!in_scope(p, truth)) continue;
    if (!p.valid) {
      ++out.skipped_invalid;
      continue;
    }
    AccuracyPoint a;
    a.t_h = p.t_h;
    a.lambda = truth.lambda_at(p.t_h);
    a.rul_true_h = truth.rul_at(p.t_h);
    a.rul_pred_h = p.rul_p50_h;
    a.ra = relative_accuracy(a.rul_true_h, a.rul_pred_h);
    out.points.push_back(a);
    ra.push_back(a.ra);
    w.push_back(a.lambda);  // w_i = λ_i (paper §6.2)
  }
  if (out.points.empty()) {
    out.mean_ra = kNaN;
    out.cra = kNaN;
    return out;
  }
  double sum = 0.0;
  for (const double r : ra) sum += r;
  out.mean_ra = sum / static_cast<double>(ra.size());
  out.cra = cumulative_relative_accuracy(ra, w);
  return out;
}

AlphaLambdaPoint alpha_lambda(std::span<const RulPrediction> predictions, const GroundTruth& truth, double alpha,
                              double lambda) {
  AlphaLambdaPoint out;
  out.lambda = lambda;
  out.t_lambda_h = truth.time_at_lambda(lambda);
  const RulPrediction* chosen = nullptr;
  for (const RulPrediction& p : predictions) {
    if (!p.valid || !in_scope(p, truth) || p.t_h > out.t_lambda_h) continue;
    if (chosen == nullptr || p.t_h >= chosen->t_h) chosen = &p;
  }
  if (chosen == nullptr) return out;
  out.has_prediction = true;
  out.prediction_t_h = chosen->t_h;
  out.rul_true_h = truth.rul_at(chosen->t_h);
  out.rul_pred_h = chosen->rul_p50_h;
  out.lower_h = (1.0 - alpha) * out.rul_true_h;
  out.upper_h = (1.0 + alpha) * out.rul_true_h;
  out.inside = out.rul_pred_h >= out.lower_h && out.rul_pred_h <= out.upper_h;
  return out;
}

PrognosticHorizon prognostic_horizon(std::span<const RulPrediction> predictions, const GroundTruth& truth, double alpha,
                                     HorizonBand band) {
  PrognosticHorizon out;
  // Scan from the last prediction backwards: t_i is the earliest time of the trailing run of inside ones.
  bool any = false;
  double earliest = 0.0;
  for (std::size_t k = predictions.size(); k-- > 0;) {
    const RulPrediction& p = predictions[k];
    if (!p.valid || !in_scope(p, truth)) continue;
    const double r_true = truth.rul_at(p.t_h);
    const double half = band == HorizonBand::kAlphaTimesEol ? alpha * truth.t_eol_h : alpha * r_true;
    if (std::abs(p.rul_p50_h - r_true) > half) break;
    any = true;
    earliest = p.t_h;
  }
  if (!any) return out;
  out.reached = true;
  out.t_h = earliest;
  out.horizon_h = truth.t_eol_h - earliest;
  return out;
}

IntervalCoverage interval_coverage(std::span<const RulPrediction> predictions, const GroundTruth& truth) {
  IntervalCoverage out;
  for (const RulPrediction& p : predictions) {
    if (!in_scope(p, truth)) continue;
    if (!p.valid) {
      ++out.skipped_invalid;
      continue;
    }
    ++out.total;
    const double r_true = truth.rul_at(p.t_h);
    if (p.rul_p05_h <= r_true && r_true <= p.rul_p95_h) ++out.inside;
  }
  out.fraction = out.total == 0 ? kNaN : static_cast<double>(out.inside) / static_cast<double>(out.total);
  return out;
}

}  // namespace phm::prognostics
