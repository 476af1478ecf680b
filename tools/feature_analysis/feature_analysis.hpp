// feature_analysis.hpp: the offline feature study of paper §4.1 and the detector study of §5 on
// plant-model data (issue 5, "Offline analysis for people"). No DDS; the plant model (plant_sim),
// the feature core and the anomaly core are called as libraries.
//
// Grid study. For every fault ratio W_f of a grid over [0, wf_max] and every replicate k, one §4
// pre-flight test of the monitored actuator is run with its own test seed, so every test draws its
// own §4.1 variations (ambient U[-40, 40] °C, friction sigma 40 %, motor sigma 1 %, step load
// N(0, 0.2 F_max) at a random instant); the monitored window gives every feature of
// phm_feature_core. Per feature:
//   accuracy    = Pearson correlation of f with W_f over all runs (§4.1);
//   precision   = mean over runs of |f - fhat(W_f)| / |fhat(W_f)|, fhat the least-squares cubic in W_f
//                 (the "relative mean error of the fitted interpolant", §4.1);
//   sensitivity = (mean f at W_f = 0.1 - mean f at W_f = 0) / std of f at W_f = 0 (sample std);
//   value at 0.6 = mean f at W_f = 0.6 (the failure threshold of the feature), and its ratio to the
//                 healthy mean.
// A level absent from the grid is read from the cubic instead (reported as such).
//
// Detector study. Degrading series: W_f of the faulted phase starts at W_f,0 = 1e-4 (§5.1) and grows
// by Eq. 7, W_f <- W_f exp(gamma dt), gamma = beta exp(alpha T_w), over each flight; one plant test per
// pre-/post-flight check with a test seed derived from the study seed. Healthy series (W_f = 0) give the
// type I figures. Both detectors of phm_anomaly_core run on the same feature series.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "phm/anomaly/cubic_map.hpp"
#include "phm/anomaly/detector_config.hpp"
#include "phm/feature/features.hpp"
#include "phm/plant_sim/params.hpp"
#include "phm/plant_sim/types.hpp"

namespace phm::feature_analysis {

// The features studied: every name of phm::feature::kFeatureNames.
inline constexpr std::size_t kFeatureCount = feature::kFeatureNames.size();
using FeatureVector = std::array<double, kFeatureCount>;
// fv and z_neg need phase-voltage sensors, which the §4 aircraft does not have.
bool needs_voltage_sensors(std::string_view feature_name);
std::optional<std::size_t> feature_index(std::string_view feature_name);

// splitmix64 of (base, index): independent, reproducible test seeds.
std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index);

struct PlantSetup {
  plant::PlantParams params = plant::default_params();
  plant::FaultModel fault_model = plant::FaultModel::kInterTurn;
  plant::InverterLevel inverter = plant::InverterLevel::kAveraged;
  int faulted_phase = 0;  // 0 = a
};

// One §4 test of the monitored actuator with W_f on the faulted phase; the features of its window.
// Throws what run_pair_test throws; a window that fails validate_window throws std::runtime_error.
FeatureVector run_one_test(const PlantSetup& setup, double fault_ratio, std::uint64_t test_seed);

// ---- grid study ---------------------------------------------------------------------------------

struct GridOptions {
  int levels = 15;  // W_f = 0, wf_max/(levels-1), ..., wf_max
  double wf_max = 0.7;
  int replicates = 20;     // tests per level, each with its own seed
  std::uint64_t seed = 1;  // test seed of (level l, replicate k) = derive_seed(seed, l * replicates + k)
  int jobs = 2;            // worker threads
};

struct GridPoint {
  double wf = 0.0;
  std::uint64_t test_seed = 0;
  FeatureVector values{};
  bool ok = false;  // false: the plant run failed (error holds why)
  std::string error;
};

std::vector<GridPoint> run_grid(const PlantSetup& setup, const GridOptions& options);

// A cubic in W_f: c0 + c1 W + c2 W^2 + c3 W^3 (least squares).
struct Cubic {
  std::array<double, 4> c{};
  double operator()(double wf) const { return c[0] + wf * (c[1] + wf * (c[2] + wf * c[3])); }
};
std::optional<Cubic> fit_cubic(const std::vector<double>& x, const std::vector<double>& y);
double pearson(const std::vector<double>& x, const std::vector<double>& y);  // NaN if undefined

// A feature NaN in more than this fraction of the runs is not a candidate (fv, z_neg without voltage
// sensors; the sequence features when the rotor turns less than min_cycles in the window).
inline constexpr double kMaxNanFraction = 0.05;

struct FeatureMetrics {
  std::string name;
  bool computable = false;  // finite in all but at most kMaxNanFraction of the successful runs
  std::size_t points = 0;   // finite values used
  std::size_t nan_runs = 0;
  double accuracy = 0.0;     // Pearson r with W_f
  double precision = 0.0;    // mean |f - fhat| / |fhat|
  double sensitivity = 0.0;  // (mean(0.1) - mean(0)) / std(0)
  double healthy_mean = 0.0, healthy_std = 0.0;
  double mean_at_01 = 0.0, mean_at_06 = 0.0;
  double ratio_06 = 0.0;  // mean_at_06 / healthy_mean
  bool at_01_from_fit = false, at_06_from_fit = false;
  Cubic fit;
};

std::vector<FeatureMetrics> evaluate(const std::vector<GridPoint>& points);

// Selection rule (docs/services/feature.md): among the computable features with |accuracy| >=
// min_accuracy (and, with current_only, not needing voltage sensors), the one with the largest
// |sensitivity|; if none reaches min_accuracy, the one with the largest |accuracy|.
struct Selection {
  std::string feature;
  std::string reason;
};
Selection select_feature(const std::vector<FeatureMetrics>& metrics, double min_accuracy, bool current_only);

// Eq. 19 on the grid points of one feature: fit_cubic_map over w_f = 1 - W_f.
anomaly::Result<anomaly::CubicMap> fit_eq19_map(const std::vector<GridPoint>& points, std::string_view feature);

// ---- detector study -----------------------------------------------------------------------------

struct DetectorStudyOptions {
  int degrading_series = 6;
  int healthy_series = 4;
  int healthy_length = 250;   // checks per healthy series
  double wf_initial = 1e-4;   // W_f,0 (§5.1)
  double wf_missed = 0.2;     // type II: not detected before W_f reaches this; the series stops there
  double wf_early = 0.01;     // detections below this W_f are counted as early (false in substance)
  int life_checks_min = 200;  // checks from W_f,0 to wf_missed at the nominal winding temperature,
  int life_checks_max = 260;  //   drawn per series (accelerated life, see the doc)
  std::uint64_t seed = 1;     // study seed: test seeds, lives and flight draws derive from it
  int jobs = 2;
};

struct DetectorSpec {
  std::string feature;  // a kFeatureNames entry
  anomaly::DetectorConfig config;
};

struct DetectorRates {
  std::string feature;
  std::string detector;  // "data" | "pf"
  std::size_t decisions = 0;
  double per_decision_type1 = 0.0;
  double per_series_false_alarm = 0.0;
  double early = 0.0;                 // fraction of degrading series detected while W_f < wf_early
  double type2 = 0.0;                 // fraction not detected before W_f reaches wf_missed
  double mean_wf_at_detection = 0.0;  // over the timely detections
  std::size_t timely = 0;
  double mean_flight_hours_at_detection = 0.0;
};

struct SeriesData {
  bool degrading = false;
  std::vector<double> flight_hours;
  std::vector<double> wf;
  std::vector<FeatureVector> values;
  std::size_t failed_runs = 0;
};

// Builds the series (the expensive part: one plant test per check).
std::vector<SeriesData> build_series(const PlantSetup& setup, const DetectorStudyOptions& options);
std::vector<DetectorRates> score_detectors(const std::vector<SeriesData>& series, const DetectorStudyOptions& options,
                                           const std::vector<DetectorSpec>& specs);

}  // namespace phm::feature_analysis
