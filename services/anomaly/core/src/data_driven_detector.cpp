// data_driven_detector.cpp: §5.2 baseline, threshold and exceedance test (see the header).
#include "phm/anomaly/data_driven_detector.hpp"

#include <algorithm>
#include <cmath>

#include "json_state.hpp"
#include "phm/anomaly/exceedance_test.hpp"

namespace phm::anomaly {

DataDrivenDetector::DataDrivenDetector(DetectorConfig config) : config_(std::move(config)) {
  if (config_.decision_horizon > 0) series_level_ = series_level_confidence(series_level_key(config_));
}

Result<DataDrivenDetector> DataDrivenDetector::create(const DetectorConfig& config) {
  using R = Result<DataDrivenDetector>;
  if (config.kind != DetectorKind::kDataDriven) return R::failure("configuration is not of kind \"data\"");
  if (auto e = validate(config)) return R::failure(e->message);
  return R::success(DataDrivenDetector(config));
}

std::size_t DataDrivenDetector::exceedances() const {
  if (!threshold_) return 0;
  const double t = signed_value(*threshold_);
  return static_cast<std::size_t>(
      std::count_if(recent_.begin(), recent_.end(), [&](double x) { return signed_value(x) > t; }));
}

AnomalyResult DataDrivenDetector::observe(double feature, double flight_hours) {
  if (!std::isfinite(feature)) {
    AnomalyResult ignored = last_;
    ignored.sample_used = false;
    return ignored;
  }
  ++samples_used_;
  AnomalyResult r = last_;
  r.sample_used = true;
  const std::size_t n = config_.baseline_size;
  if (baseline_.size() < n) {
    baseline_.push_back(feature);
    if (baseline_.size() == n) {
      std::vector<double> sorted;
      sorted.reserve(n);
      for (double x : baseline_) sorted.push_back(signed_value(x));
      std::sort(sorted.begin(), sorted.end());
      threshold_ = signed_value(sorted[threshold_rank(n, config_.threshold_quantile) - 1]);
    }
    r.baseline_ready = baseline_.size() == n;
    r.confidence = 0.0;
    last_ = r;
    return r;
  }
  recent_.push_back(feature);
  if (recent_.size() > config_.window_size) recent_.pop_front();
  // Decisions only on a full window: a partial one has too little evidence for the stated level.
  if (recent_.size() != config_.window_size) {
    r.confidence = 0.0;
  } else if (series_level_) {
    r.confidence = (*series_level_)[exceedances()];  // series level over decision_horizon decisions
  } else {
    r.confidence = exceedance_confidence(exceedances(), config_.window_size, n, config_.threshold_quantile);
  }
  if (!r.detected && r.confidence >= config_.confidence_level) {
    r.detected = true;
    r.detection_flight_hours = flight_hours;
  }
  last_ = r;
  return r;
}

std::string DataDrivenDetector::serialize() const {
  nlohmann::json j = detail::state_envelope(DetectorKind::kDataDriven, config_, last_, samples_used_);
  j["baseline"] = baseline_;
  j["threshold"] = threshold_ ? nlohmann::json(*threshold_) : nlohmann::json(nullptr);
  j["recent"] = std::vector<double>(recent_.begin(), recent_.end());
  return j.dump();
}

Result<DataDrivenDetector> DataDrivenDetector::deserialize(const std::string& json) {
  using R = Result<DataDrivenDetector>;
  auto opened = detail::open_state(json, DetectorKind::kDataDriven);
  if (!opened) return R::failure(opened.error);
  const nlohmann::json& j = opened.value->doc;
  const DetectorConfig& config = opened.value->config;
  try {
    DataDrivenDetector d(config);
    d.last_ = opened.value->last;
    d.samples_used_ = opened.value->samples_used;
    d.baseline_ = j.at("baseline").get<std::vector<double>>();
    const auto recent = j.at("recent").get<std::vector<double>>();
    d.recent_.assign(recent.begin(), recent.end());
    const std::size_t n = d.config_.baseline_size;
    if (d.baseline_.size() > n || !detail::all_finite(d.baseline_) || !detail::all_finite(recent) ||
        d.recent_.size() > d.config_.window_size || (d.baseline_.size() < n && !d.recent_.empty())) {
      return R::failure("detector state is inconsistent with its configuration");
    }
    // The threshold is a function of the baseline: recompute it and require the stored one to match.
    if (d.baseline_.size() == n) {
      DataDrivenDetector check(config);
      for (double x : d.baseline_) check.observe(x, 0.0);
      if (j.at("threshold").is_null() || j.at("threshold").get<double>() != *check.threshold_) {
        return R::failure("stored threshold does not match the stored baseline");
      }
      d.threshold_ = check.threshold_;
    } else if (!j.at("threshold").is_null()) {
      return R::failure("threshold stored before the baseline is complete");
    }
    return R::success(std::move(d));
  } catch (const nlohmann::json::exception& e) {
    return R::failure(std::string("detector state: ") + e.what());
  }
}

}  // namespace phm::anomaly
