// feature_analysis.cpp: see feature_analysis.hpp.
#include "feature_analysis.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <thread>

#include "phm/anomaly/detector_factory.hpp"
#include "phm/feature/window.hpp"
#include "phm/plant_sim/pair_test.hpp"
#include "phm/plant_sim/thermal.hpp"

namespace phm::feature_analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Runs job(i) for i in [0, n) on `jobs` threads; every job writes only its own slot.
void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) job(i);
  };
  std::vector<std::thread> pool;
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(n)));
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? kNaN : s / static_cast<double>(v.size());
}
double sample_std(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
}  // namespace

bool needs_voltage_sensors(std::string_view name) { return name == "fv" || name == "z_neg"; }

std::optional<std::size_t> feature_index(std::string_view name) {
  for (std::size_t k = 0; k < kFeatureCount; ++k) {
    if (feature::kFeatureNames[k] == name) return k;
  }
  return std::nullopt;
}

std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(base ^ mix(index));
}

FeatureVector run_one_test(const PlantSetup& setup, double fault_ratio, std::uint64_t test_seed) {
  plant::HealthState monitored;
  monitored.fault_ratio[static_cast<std::size_t>(setup.faulted_phase)] = fault_ratio;
  plant::TestOptions o;
  o.seed = test_seed;  // the §4.1 variations of this test are drawn from it (ambient left NaN: drawn)
  o.inverter = setup.inverter;
  o.fault_model = setup.fault_model;
  const plant::PairTestResult r = plant::run_pair_test(setup.params, monitored, plant::HealthState{}, o);
  const plant::AcquisitionWindow& w = r.monitored;
  const feature::WindowView v = feature::make_view(w, "monitored");
  if (auto rej = feature::validate_window(v, feature::ValidationLimits{})) {
    throw std::runtime_error("plant window rejected: " + rej->message);
  }
  const feature::Features f = feature::compute_features(v, feature::FeatureOptions{});
  FeatureVector out{};
  for (std::size_t k = 0; k < kFeatureCount; ++k) out[k] = *feature::feature_value(f, feature::kFeatureNames[k]);
  return out;
}

std::vector<GridPoint> run_grid(const PlantSetup& setup, const GridOptions& o) {
  if (o.levels < 2 || o.replicates < 1 || !(o.wf_max > 0.0 && o.wf_max < 1.0)) {
    throw std::invalid_argument("grid: need >= 2 levels, >= 1 replicate and 0 < wf_max < 1");
  }
  const std::size_t n = static_cast<std::size_t>(o.levels) * static_cast<std::size_t>(o.replicates);
  std::vector<GridPoint> points(n);
  parallel_for(n, o.jobs, [&](std::size_t i) {
    const std::size_t level = i / static_cast<std::size_t>(o.replicates);
    GridPoint& p = points[i];
    p.wf = o.wf_max * static_cast<double>(level) / static_cast<double>(o.levels - 1);
    p.test_seed = derive_seed(o.seed, i);
    try {
      p.values = run_one_test(setup, p.wf, p.test_seed);
      p.ok = true;
    } catch (const std::exception& e) {
      p.error = e.what();
      p.values.fill(kNaN);
    }
  });
  return points;
}

std::optional<Cubic> fit_cubic(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 4) return std::nullopt;
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = x[static_cast<std::size_t>(k)];
    a(k, 0) = 1.0;
    a(k, 1) = w;
    a(k, 2) = w * w;
    a(k, 3) = w * w * w;
    b(k) = y[static_cast<std::size_t>(k)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4) return std::nullopt;
  const Eigen::Vector4d c = qr.solve(b);
  if (!c.allFinite()) return std::nullopt;
  return Cubic{{c(0), c(1), c(2), c(3)}};
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) return kNaN;
  const double mx = mean_of(x), my = mean_of(y);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxy += (x[k] - mx) * (y[k] - my);
    sxx += (x[k] - mx) * (x[k] - mx);
    syy += (y[k] - my) * (y[k] - my);
  }
  if (!(sxx > 0.0) || !(syy > 0.0)) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

std::vector<FeatureMetrics> evaluate(const std::vector<GridPoint>& points) {
  std::vector<FeatureMetrics> out;
  for (std::size_t k = 0; k < kFeatureCount; ++k) {
    FeatureMetrics m;
    m.name = std::string(feature::kFeatureNames[k]);
    std::vector<double> wf, f;
    std::map<double, std::vector<double>> by_level;
    std::size_t runs = 0;
    for (const GridPoint& p : points) {
      if (!p.ok) continue;
      ++runs;
      if (!std::isfinite(p.values[k])) {
        ++m.nan_runs;  // the detectors ignore such a sample; the metrics use the finite ones
        continue;
      }
      wf.push_back(p.wf);
      f.push_back(p.values[k]);
      by_level[p.wf].push_back(p.values[k]);
    }
    m.points = f.size();
    m.computable = !f.empty() && static_cast<double>(m.nan_runs) <= kMaxNanFraction * static_cast<double>(runs);
    if (!m.computable) {
      out.push_back(m);
      continue;
    }
    m.accuracy = pearson(wf, f);
    const std::optional<Cubic> fit = fit_cubic(wf, f);
    if (fit) {
      m.fit = *fit;
      double rel = 0.0;
      for (std::size_t i = 0; i < f.size(); ++i) rel += std::abs(f[i] - m.fit(wf[i])) / std::abs(m.fit(wf[i]));
      m.precision = rel / static_cast<double>(f.size());
    } else {
      m.precision = kNaN;
    }
    // The level nearest to `target`, or the cubic when the grid has none within 1e-9.
    auto level_mean = [&](double target, bool& from_fit) {
      for (const auto& [level, values] : by_level) {
        if (std::abs(level - target) < 1e-9) {
          from_fit = false;
          return mean_of(values);
        }
      }
      from_fit = true;
      return fit ? m.fit(target) : kNaN;
    };
    bool healthy_from_fit = false;
    m.healthy_mean = level_mean(0.0, healthy_from_fit);
    m.healthy_std = by_level.count(0.0) ? sample_std(by_level.at(0.0)) : kNaN;
    m.mean_at_01 = level_mean(0.1, m.at_01_from_fit);
    m.mean_at_06 = level_mean(0.6, m.at_06_from_fit);
    m.sensitivity = (m.mean_at_01 - m.healthy_mean) / m.healthy_std;
    m.ratio_06 = m.mean_at_06 / m.healthy_mean;
    out.push_back(m);
  }
  return out;
}

Selection select_feature(const std::vector<FeatureMetrics>& metrics, double min_accuracy, bool current_only) {
  const FeatureMetrics* best = nullptr;
  for (const FeatureMetrics& m : metrics) {
    if (!m.computable || !std::isfinite(m.accuracy) || !std::isfinite(m.sensitivity)) continue;
    if (current_only && needs_voltage_sensors(m.name)) continue;
    if (std::abs(m.accuracy) < min_accuracy) continue;
    if (!best || std::abs(m.sensitivity) > std::abs(best->sensitivity)) best = &m;
  }
  char buf[320];
  if (best) {
    std::snprintf(buf, sizeof buf,
                  "largest |sensitivity| (%.3g healthy std per 0.1 of W_f) among the %sfeatures with "
                  "|accuracy| >= %.2f (its accuracy %.3f, precision %.2f %%)",
                  best->sensitivity, current_only ? "current-only " : "", min_accuracy, best->accuracy,
                  100.0 * best->precision);
    return {best->name, buf};
  }
  for (const FeatureMetrics& m : metrics) {
    if (!m.computable || !std::isfinite(m.accuracy)) continue;
    if (current_only && needs_voltage_sensors(m.name)) continue;
    if (!best || std::abs(m.accuracy) > std::abs(best->accuracy)) best = &m;
  }
  if (!best) return {"", "no computable feature"};
  std::snprintf(buf, sizeof buf, "no feature reaches |accuracy| %.2f; largest |accuracy| (%.3f)", min_accuracy,
                best->accuracy);
  return {best->name, buf};
}

anomaly::Result<anomaly::CubicMap> fit_eq19_map(const std::vector<GridPoint>& points, std::string_view feature) {
  const std::optional<std::size_t> k = feature_index(feature);
  if (!k) return anomaly::Result<anomaly::CubicMap>::failure("unknown feature '" + std::string(feature) + "'");
  std::vector<double> w, f;
  for (const GridPoint& p : points) {
    if (!p.ok || !std::isfinite(p.values[*k])) continue;
    w.push_back(1.0 - p.wf);  // Eq. 19's variable is w_f = 1 - W_f, as CubicMap::operator() takes it
    f.push_back(p.values[*k]);
  }
  return anomaly::fit_cubic_map(std::move(w), std::move(f));
}

// ---- detector study -----------------------------------------------------------------------------

namespace {

// The checks of one series: W_f and flight hours per check. Two checks per flight (pre and post);
// the fault grows over the flight by Eq. 7 at the flight's mean winding temperature.
struct Trajectory {
  std::vector<double> wf, flight_hours;
};

constexpr double kAlphaPerC = std::numbers::ln2 / 10.0;  // Eq. 7 alpha: the rate doubles every 10 °C
constexpr double kCruiseAmbientC = -54.0;                // §5.1
constexpr double kMeanLoadFraction = 0.2;                // mean actuator load in flight, of nominal

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Mean winding temperature over one flight (Eq. 4, plant_sim/thermal.hpp) from a ground ambient:
// the ambient goes linearly from the ground value to -54 °C and back (§5.1); its mean is used.
double flight_winding_temp_c(const plant::PlantParams& p, double ground_c, double hours) {
  const double ambient = 0.5 * (ground_c + kCruiseAmbientC);
  const double i_rms = plant::phase_current_rms_for_force(p, kMeanLoadFraction * p.screw.nominal_force_n);
  return plant::segment_winding_temperature(p, hours * 3600.0, ambient, i_rms, ground_c).mean_winding_temp_c;
}

Trajectory make_trajectory(const plant::PlantParams& p, const DetectorStudyOptions& o, std::uint64_t series_seed,
                           bool degrading) {
  std::mt19937_64 rng(series_seed);
  // beta: the series' life from W_f,0 to wf_missed is `life` checks at the nominal temperature (0 °C
  // on the ground, a 1.5 h flight); each flight then grows W_f by exp(gamma dt) at its own temperature.
  const double life = o.life_checks_min + (o.life_checks_max - o.life_checks_min) * uniform(rng);
  const double nominal_tw = flight_winding_temp_c(p, 0.0, 1.5);
  const double beta_per_h = std::log(o.wf_missed / o.wf_initial) /
                            (0.5 * life * 1.5 * std::exp(kAlphaPerC * nominal_tw));
  Trajectory t;
  double wf = degrading ? o.wf_initial : 0.0, hours = 0.0;
  const std::size_t cap = degrading ? static_cast<std::size_t>(4 * o.life_checks_max)
                                    : static_cast<std::size_t>(o.healthy_length);
  while (t.wf.size() < cap) {
    if (degrading && wf >= o.wf_missed) break;
    t.wf.push_back(wf);  // pre-flight check
    t.flight_hours.push_back(hours);
    const double duration_h = 1.5 + (uniform(rng) - 0.5);  // 1.0 .. 2.0 h, mean 1.5 (§5.1)
    const double ground_c = -40.0 + 80.0 * uniform(rng);
    const double tw = flight_winding_temp_c(p, ground_c, duration_h);
    if (degrading) wf = std::min(0.95, wf * std::exp(beta_per_h * std::exp(kAlphaPerC * tw) * duration_h));  // Eq. 7
    hours += duration_h;
    if (t.wf.size() >= cap || (degrading && wf >= o.wf_missed)) break;
    t.wf.push_back(wf);  // post-flight check
    t.flight_hours.push_back(hours);
    hours += 0.5;  // turn-around on the ground: no growth
  }
  return t;
}

}  // namespace

std::vector<SeriesData> build_series(const PlantSetup& setup, const DetectorStudyOptions& o) {
  const std::size_t n_series = static_cast<std::size_t>(o.degrading_series + o.healthy_series);
  std::vector<SeriesData> series(n_series);
  struct Job {
    std::size_t series, check;
  };
  std::vector<Job> jobs;
  for (std::size_t s = 0; s < n_series; ++s) {
    const bool degrading = s < static_cast<std::size_t>(o.degrading_series);
    const Trajectory t = make_trajectory(setup.params, o, derive_seed(o.seed, 1'000'000 + s), degrading);
    series[s].degrading = degrading;
    series[s].wf = t.wf;
    series[s].flight_hours = t.flight_hours;
    series[s].values.assign(t.wf.size(), FeatureVector{});
    for (std::size_t c = 0; c < t.wf.size(); ++c) jobs.push_back({s, c});
  }
  std::vector<std::uint8_t> failed(jobs.size(), 0);
  parallel_for(jobs.size(), o.jobs, [&](std::size_t i) {
    const Job& j = jobs[i];
    SeriesData& s = series[j.series];
    // One plant test per check; its seed is unique to (study seed, series, check).
    const std::uint64_t test_seed = derive_seed(o.seed, j.series * 100'000 + j.check);
    try {
      s.values[j.check] = run_one_test(setup, s.wf[j.check], test_seed);
    } catch (const std::exception&) {
      s.values[j.check].fill(kNaN);  // the detectors ignore a non-finite feature
      failed[i] = 1;
    }
  });
  for (std::size_t i = 0; i < jobs.size(); ++i) series[jobs[i].series].failed_runs += failed[i];
  return series;
}

std::vector<DetectorRates> score_detectors(const std::vector<SeriesData>& series, const DetectorStudyOptions& o,
                                           const std::vector<DetectorSpec>& specs) {
  std::vector<DetectorRates> out;
  for (const DetectorSpec& spec : specs) {
    const std::optional<std::size_t> k = feature_index(spec.feature);
    if (!k) throw std::invalid_argument("unknown feature '" + spec.feature + "'");
    DetectorRates r;
    r.feature = spec.feature;
    r.detector = std::string(anomaly::to_string(spec.config.kind));
    std::size_t flagged = 0, alarmed = 0, healthy = 0, degrading = 0, early = 0, missed = 0;
    double wf_sum = 0.0, hours_sum = 0.0;
    const std::size_t first_decision = spec.config.baseline_size + spec.config.window_size - 1;
    for (std::size_t s = 0; s < series.size(); ++s) {
      anomaly::DetectorConfig c = spec.config;
      c.seed = derive_seed(o.seed, 2'000'000 + s);  // the filter's own random numbers, per series
      auto made = anomaly::make_detector(c);
      if (!made) throw std::invalid_argument("detector configuration: " + made.error);
      anomaly::Detector& d = **made.value;
      const SeriesData& x = series[s];
      std::optional<std::size_t> detected_at;
      for (std::size_t i = 0; i < x.values.size(); ++i) {
        const anomaly::AnomalyResult res = d.observe(x.values[i][*k], x.flight_hours[i]);
        if (!x.degrading && i >= first_decision) {
          ++r.decisions;
          flagged += res.confidence >= c.confidence_level ? 1 : 0;
        }
        if (res.detected && !detected_at) detected_at = i;
      }
      if (!x.degrading) {
        ++healthy;
        alarmed += detected_at ? 1 : 0;
        continue;
      }
      ++degrading;
      if (!detected_at) {
        ++missed;
      } else if (x.wf[*detected_at] < o.wf_early) {
        ++early;
      } else {
        ++r.timely;
        wf_sum += x.wf[*detected_at];
        hours_sum += x.flight_hours[*detected_at];
      }
    }
    r.per_decision_type1 = r.decisions ? static_cast<double>(flagged) / static_cast<double>(r.decisions) : kNaN;
    r.per_series_false_alarm = healthy ? static_cast<double>(alarmed) / static_cast<double>(healthy) : kNaN;
    r.early = degrading ? static_cast<double>(early) / static_cast<double>(degrading) : kNaN;
    r.type2 = degrading ? static_cast<double>(missed) / static_cast<double>(degrading) : kNaN;
    r.mean_wf_at_detection = r.timely ? wf_sum / static_cast<double>(r.timely) : kNaN;
    r.mean_flight_hours_at_detection = r.timely ? hours_sum / static_cast<double>(r.timely) : kNaN;
    out.push_back(r);
  }
  return out;
}

}  // namespace phm::feature_analysis
