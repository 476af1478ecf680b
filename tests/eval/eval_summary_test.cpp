// Unit tests of the summary computations of phm-eval (tools/eval/eval_summary.hpp) on hand-computed cases.
#include "eval_summary.hpp"
#include "eval_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace phm::eval {
namespace {

// A life with the faulty actuator at index 0 and the healthy one at 1.
LifeResult make_life(const std::string& name, double t_eol_h) {
  LifeResult l;
  l.dataset = name;
  l.actuators = {"ema_l1", "ema_l2"};
  l.winding_fault = {true, false};
  l.t_eol_h = t_eol_h;
  l.outputs.resize(1);
  return l;
}

void detect(ActuatorOutputs& o, std::uint64_t test, double hours, double wf) {
  o.detection_test = test;
  o.detection_h = hours;
  o.wf_at_detection = wf;
}

Configuration config_with_baseline(std::size_t baseline) {
  Configuration c;
  c.feature = "fv";
  c.detector = "data";
  c.anomaly.detector.baseline_size = baseline;
  c.anomaly.detector.confidence_level = 0.95;
  return c;
}

// t_EOL = 100 h; predictions at 20 h (true RUL 80, p50 80), 50 h (true 50, p50 58), 80 h (true 20, p50 10).
// t_D = 20 h, so λ = 0, 0.375, 0.75 and RA = 1, 0.84, 0.5 (Eq. 26).
void add_predictions(ActuatorOutputs& o) {
  o.rul.push_back(RulRecord{3, 20.0, true, 70.0, 80.0, 90.0});
  o.rul.push_back(RulRecord{5, 50.0, true, 55.0, 58.0, 65.0});
  o.rul.push_back(RulRecord{7, 80.0, true, 5.0, 10.0, 30.0});
}

TEST(EvalSummary, DetectionClassesFollowTheOnsetAndMissedLevels) {
  const SummaryOptions o;  // onset 0.01, missed 0.2
  EXPECT_EQ(classify_detection(true, false, kNaN, o), DetectionClass::kNone);
  EXPECT_EQ(classify_detection(true, true, 0.005, o), DetectionClass::kFalseEarly);
  EXPECT_EQ(classify_detection(true, true, 0.01, o), DetectionClass::kTimely);
  EXPECT_EQ(classify_detection(true, true, 0.2, o), DetectionClass::kTimely);
  EXPECT_EQ(classify_detection(true, true, 0.21, o), DetectionClass::kLate);
  EXPECT_EQ(classify_detection(false, true, 0.0, o), DetectionClass::kHealthyFalse);
  EXPECT_EQ(classify_detection(false, false, kNaN, o), DetectionClass::kNone);
}

TEST(EvalSummary, ErrorRatesAndMeanFaultRatioOnThreeLives) {
  std::vector<LifeResult> lives{make_life("a", kNaN), make_life("b", kNaN), make_life("c", kNaN)};
  detect(lives[0].outputs[0][0], 9, 30.0, 0.10);   // timely
  detect(lives[1].outputs[0][0], 4, 10.0, 0.005);  // false (early)
  detect(lives[1].outputs[0][1], 6, 12.0, 0.0);    // false (healthy actuator)
  detect(lives[2].outputs[0][0], 11, 50.0, 0.30);  // late: a type II event, counted in the mean W_f
  // Healthy actuator of life a: 4 decisions, baseline 1 -> decisions 1..3 count, one at >= 0.95.
  for (double c : {0.0, 0.5, 0.96, 0.1}) lives[0].outputs[0][1].anomaly.push_back(AnomalyRecord{1, 0.0, c, false});
  const ConfigSummary s = summarize(lives, 0, config_with_baseline(1), SummaryOptions{});
  EXPECT_EQ(s.faulty_series, 3u);
  EXPECT_EQ(s.healthy_series, 3u);
  EXPECT_EQ(s.timely, 1u);
  EXPECT_EQ(s.false_early, 1u);
  EXPECT_EQ(s.late, 1u);
  EXPECT_EQ(s.healthy_false, 1u);
  EXPECT_DOUBLE_EQ(s.type1_rate, 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(s.type2_rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.mean_wf_at_detection, (0.10 + 0.30) / 2.0);
  EXPECT_DOUBLE_EQ(s.mean_hours_at_detection, (30.0 + 50.0) / 2.0);
  EXPECT_EQ(s.healthy_decisions, 3u);
  EXPECT_EQ(s.healthy_decisions_alarm, 1u);
  EXPECT_DOUBLE_EQ(s.healthy_per_decision_type1, 1.0 / 3.0);
  EXPECT_EQ(s.scored_lives, 0u);  // no end of life known: no prognosis figure
  EXPECT_TRUE(std::isnan(s.mean_ra));
}

TEST(EvalSummary, MissedFaultWithoutAnyDetectionIsTypeTwo) {
  std::vector<LifeResult> lives{make_life("a", 100.0)};
  const ConfigSummary s = summarize(lives, 0, config_with_baseline(100), SummaryOptions{});
  EXPECT_EQ(s.missed_none, 1u);
  EXPECT_DOUBLE_EQ(s.type2_rate, 1.0);
  EXPECT_DOUBLE_EQ(s.type1_rate, 0.0);
  EXPECT_TRUE(std::isnan(s.mean_wf_at_detection));
}

TEST(EvalSummary, PrognosisFiguresOnHandComputedPredictions) {
  std::vector<LifeResult> lives{make_life("a", 100.0)};
  detect(lives[0].outputs[0][0], 3, 20.0, 0.1);
  add_predictions(lives[0].outputs[0][0]);
  const LifeMetrics m = life_metrics(lives[0], 0, SummaryOptions{});
  ASSERT_TRUE(m.scored);
  EXPECT_DOUBLE_EQ(m.t_detect_h, 20.0);
  EXPECT_NEAR(m.accuracy.mean_ra, (1.0 + 0.84 + 0.5) / 3.0, 1e-12);
  // Eq. 27, w = λ: (0·1 + 0.375·0.84 + 0.75·0.5) / 1.125.
  EXPECT_NEAR(m.accuracy.cra, (0.375 * 0.84 + 0.75 * 0.5) / 1.125, 1e-12);
  EXPECT_EQ(m.accuracy.in_scope, 3u);
  EXPECT_EQ(m.accuracy.inside_cone, 2u);  // |58 − 50| = 8 <= 10 inside; |10 − 20| = 10 > 4 outside
  EXPECT_TRUE(m.alpha_lambda_05);         // t_λ = 60 h: the latest prediction is the one at 50 h, inside
  EXPECT_FALSE(m.ph_cone_reached);        // the last prediction is outside the cone
  EXPECT_TRUE(m.ph_reached);              // Saxena band ±α·t_EOL = ±20 h holds from 20 h on
  EXPECT_DOUBLE_EQ(m.ph_h, 80.0);
  EXPECT_EQ(m.covered, 2u);  // 80 in [70, 90], 50 not in [55, 65], 20 in [5, 30]
  EXPECT_EQ(m.covered_total, 3u);
  // RA at t_λ = 20 + 80 λ for λ = 0.1 … 0.9: the prediction at 20 h for λ ≤ 0.3 (RA 1), at 50 h for
  // 0.4 … 0.7 (0.84), at 80 h for 0.8 and 0.9 (0.5).
  EXPECT_NEAR(m.accuracy.mean_ra_lambda_grid, (3 * 1.0 + 4 * 0.84 + 2 * 0.5) / 9.0, 1e-12);

  const ConfigSummary s = summarize(lives, 0, config_with_baseline(100), SummaryOptions{});
  EXPECT_DOUBLE_EQ(s.mean_ra_lambda_grid, m.accuracy.mean_ra_lambda_grid);
  EXPECT_EQ(s.scored_lives, 1u);
  EXPECT_DOUBLE_EQ(s.mean_ra, m.accuracy.mean_ra);
  EXPECT_DOUBLE_EQ(s.mean_cra, m.accuracy.cra);
  EXPECT_DOUBLE_EQ(s.alpha_lambda_fraction, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.coverage, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.mean_ph_h, 80.0);
}

// Checks every hour with the faulty actuator's W_f given by `wf(t)` (the healthy one at 0).
template <class F>
void add_checks(LifeResult& l, double until_h, F wf) {
  for (int k = 0; k <= static_cast<int>(until_h); ++k) {
    TestRecord t;
    t.test_id = static_cast<std::uint64_t>(k + 1);
    t.flight_hours = k;
    t.wf_true = {wf(static_cast<double>(k)), 0.0};
    l.tests.push_back(t);
  }
}

TEST(EvalSummary, ExactStateReferenceIsExactForAConstantGrowthRate) {
  // Eq. 7 with a constant rate: W_f = 1e-4 e^{0.02 t}, end of life at W_f = 0.6, t_EOL = ln(6000) / 0.02.
  const double t_eol = std::log(6000.0) / 0.02;
  LifeResult l = make_life("a", t_eol);
  add_checks(l, 400.0, [](double t) { return 1e-4 * std::exp(0.02 * t); });
  const std::vector<prognostics::RulPrediction> at{{100.0, 0, 0, 0, true}, {300.5, 0, 0, 0, true}};
  const auto ref = exact_state_reference(l, 0, at, 0.6);
  ASSERT_EQ(ref.size(), 2u);
  ASSERT_TRUE(ref[0].valid);
  EXPECT_NEAR(ref[0].rul_p50_h, t_eol - 100.0, 1e-9);
  // At 300.5 h the latest check is the one at 300 h: the reference starts from it.
  EXPECT_NEAR(ref[1].rul_p50_h, t_eol - 300.0, 1e-9);
  EXPECT_DOUBLE_EQ(ref[1].rul_p05_h, ref[1].rul_p50_h);
  EXPECT_DOUBLE_EQ(ref[1].rul_p95_h, ref[1].rul_p50_h);
}

TEST(EvalSummary, ExposureStateReferenceIsExactForAConstantClimate) {
  // Every hour one segment at a constant ambient and load, the winding at its steady state: the exposure
  // grows by the same amount each hour, and W_f = 1e-4 e^{0.002 E}. The futures have no spread, so the
  // reference's band is a point: the hours the futures take to accumulate the exposure still needed.
  prognostics::ExposureConfig x;
  x.climate.takeoff_spread_h = x.climate.landing_spread_h = x.climate.cruise_spread_h = 0.0;
  x.climate.takeoff_load_spread = x.climate.cruise_load_spread = x.climate.landing_load_spread = 0.0;
  x.climate.ground_min_c = x.climate.ground_max_c = 10.0;
  x.future_paths = 4;
  x.future_missions = 256;
  const double ambient = 10.0, load = 0.3;
  x.initial_winding_temp_c = plant::segment_winding_temperature(x.params, 1e7, ambient,
                                                                plant::phase_current_rms_for_load(x.params, load),
                                                                ambient)
                                 .final_winding_temp_c;
  const prognostics::FutureExposure future(x);
  const double per_hour = std::exp(x.law.alpha_per_c * (x.initial_winding_temp_c - x.law.reference_temp_c));
  LifeResult l = make_life("a", 1000.0);
  for (int k = 0; k <= 200; ++k) {
    TestRecord t;
    t.test_id = static_cast<std::uint64_t>(k + 1);
    t.flight_hours = k;
    if (k > 0) t.segments.push_back(ema_sim::SegmentInput{1.0, ambient, ambient, load, static_cast<std::uint32_t>(k)});
    t.wf_true = {1e-4 * std::exp(0.002 * per_hour * k), 0.0};
    l.tests.push_back(t);
  }
  const std::vector<prognostics::RulPrediction> at{{100.0, 0, 0, 0, true}, {150.0, 0, 0, 0, true}};
  const auto ref = exposure_state_reference(l, 0, at, 0.6, x, future);
  ASSERT_EQ(ref.size(), 2u);
  for (const prognostics::RulPrediction& r : ref) {
    ASSERT_TRUE(r.valid);
    const double need = (std::log(0.6) - std::log(1e-4 * std::exp(0.002 * per_hour * r.t_h))) / 0.002;
    EXPECT_NEAR(r.rul_p50_h, future.hours_to(0, need), 1e-6 * r.rul_p50_h);
    EXPECT_DOUBLE_EQ(r.rul_p05_h, r.rul_p50_h);
    EXPECT_DOUBLE_EQ(r.rul_p95_h, r.rul_p50_h);
  }
  EXPECT_GT(ref[0].rul_p50_h, ref[1].rul_p50_h);
}

TEST(EvalSummary, ExactStateReferenceUsesTheMeanRateSoFarAndStartsFromTheLatestValue) {
  // The rate doubles at 50 h: at 80 h the reference's rate is the least-squares slope of ln W_f over the
  // 81 checks 0..80 h, computed here independently, and its start the true value at 80 h.
  auto wf = [](double t) { return t < 50.0 ? 1e-3 * std::exp(0.01 * t) : 1e-3 * std::exp(0.5 + 0.02 * (t - 50.0)); };
  LifeResult l = make_life("a", 500.0);
  add_checks(l, 200.0, wf);
  double mt = 0, my = 0;
  for (int k = 0; k <= 80; ++k) {
    mt += k / 81.0;
    my += std::log(wf(k)) / 81.0;
  }
  double sxy = 0, sxx = 0;
  for (int k = 0; k <= 80; ++k) {
    sxy += (k - mt) * (std::log(wf(k)) - my);
    sxx += (k - mt) * (k - mt);
  }
  const double gamma = sxy / sxx;
  EXPECT_GT(gamma, 0.01);
  EXPECT_LT(gamma, 0.02);
  const std::vector<prognostics::RulPrediction> at{{-1.0, 0, 0, 0, true}, {80.0, 0, 0, 0, true}, {10.0, 0, 0, 0, true}};
  const auto ref = exact_state_reference(l, 0, at, 0.6);
  ASSERT_EQ(ref.size(), 3u);
  EXPECT_FALSE(ref[0].valid);  // no check yet
  ASSERT_TRUE(ref[1].valid);
  EXPECT_NEAR(ref[1].rul_p50_h, (std::log(0.6) - std::log(wf(80.0))) / gamma, 1e-9);
  EXPECT_FALSE(ref[2].valid);  // out of order
}

TEST(EvalSummary, ExactStateReferenceIsScoredAtTheSystemsOwnPredictionTimes) {
  const double t_eol = std::log(6000.0) / 0.02;
  LifeResult l = make_life("a", t_eol);
  add_checks(l, 430.0, [](double t) { return 1e-4 * std::exp(0.02 * t); });
  detect(l.outputs[0][0], 3, 300.0, 0.04);
  l.outputs[0][0].rul.push_back(RulRecord{301, 300.0, true, 50.0, 100.0, 150.0});
  l.outputs[0][0].rul.push_back(RulRecord{302, 350.0, false});  // invalid: the reference is not scored here
  l.outputs[0][0].rul.push_back(RulRecord{401, 400.0, true, 10.0, 20.0, 40.0});
  const LifeMetrics m = life_metrics(l, 0, SummaryOptions{});
  ASSERT_TRUE(m.scored);
  EXPECT_EQ(m.reference.in_scope, 2u);
  EXPECT_NEAR(m.reference.mean_ra, 1.0, 1e-9);  // a constant rate: the exact state predicts it exactly
  EXPECT_NEAR(m.reference.cra, 1.0, 1e-9);
  EXPECT_EQ(m.reference.inside_cone, 2u);
  const ConfigSummary s = summarize({l}, 0, config_with_baseline(100), SummaryOptions{});
  EXPECT_NEAR(s.reference_mean_ra, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.reference_alpha_lambda_fraction, 1.0);
  EXPECT_LT(s.mean_ra, 0.9);  // the system's own predictions are not
}

TEST(EvalSummary, InvalidPredictionsAreCountedApartAndDoNotScore) {
  std::vector<LifeResult> lives{make_life("a", 100.0)};
  add_predictions(lives[0].outputs[0][0]);
  lives[0].outputs[0][0].rul.insert(lives[0].outputs[0][0].rul.begin() + 1, RulRecord{4, 30.0, false});
  const LifeMetrics m = life_metrics(lives[0], 0, SummaryOptions{});
  EXPECT_EQ(m.accuracy.skipped_invalid, 1u);
  EXPECT_EQ(m.accuracy.in_scope, 3u);
  EXPECT_NEAR(m.accuracy.mean_ra, (1.0 + 0.84 + 0.5) / 3.0, 1e-12);
}

TEST(EvalSummary, CraAgainstLambdaUsesThePredictionsUpToEachLambda) {
  std::vector<LifeResult> lives{make_life("a", 100.0)};
  add_predictions(lives[0].outputs[0][0]);
  const LifeMetrics m = life_metrics(lives[0], 0, SummaryOptions{});
  const std::vector<double> cra = cra_versus_lambda(m, {0.2, 0.5, 1.0});
  EXPECT_TRUE(std::isnan(cra[0]));  // only λ = 0: Σw = 0
  EXPECT_NEAR(cra[1], 0.84, 1e-12);
  EXPECT_NEAR(cra[2], m.accuracy.cra, 1e-12);
}

TEST(EvalSummary, PredictionsCsvHasTheDocumentedHeaderAndTruth) {
  std::vector<LifeResult> lives{make_life("a", 100.0)};
  add_predictions(lives[0].outputs[0][0]);
  const auto path = std::filesystem::temp_directory_path() / "phm_eval_predictions_test.csv";
  write_predictions_csv(path, lives, 0);
  std::ifstream in(path);
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(header, "dataset,t_pred_h,lambda,rul_true_h,rul_p05_h,rul_p50_h,rul_p95_h");
  EXPECT_EQ(first, "a,20,0,80,70,80,90");
  EXPECT_EQ(second, "a,50,0.375,50,55,58,65");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace phm::eval
