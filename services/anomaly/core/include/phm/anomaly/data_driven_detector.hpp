// data_driven_detector.hpp: the data-driven anomaly detector of paper §5.2.
//
// Baseline: the first baseline_size finite feature values, then frozen (updating it would let a slow
// fault drag the baseline along, and the premise of §5.2 is that the first flights are healthy).
// Threshold: the order statistic covering threshold_quantile of the baseline (exceedance_test.hpp).
// Decision: over the last window_size values, the count of exceedances is tested against its exact
// healthy (beta-binomial) distribution; confidence = P_H0(K < k), detection when >= confidence_level.
// With Tail::kLower the same is done on the negated feature (a fault lowers it).
// With decision_horizon H > 0 the confidence is the series-level C_H(k) instead (exceedance_test.hpp):
// confidence_level then bounds the false-alarm probability of a healthy series over H decisions.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "phm/anomaly/detector.hpp"

namespace phm::anomaly {

class DataDrivenDetector final : public Detector {
 public:
  // Validates the configuration; config.kind must be kDataDriven.
  static Result<DataDrivenDetector> create(const DetectorConfig& config);
  static Result<DataDrivenDetector> deserialize(const std::string& json);

  AnomalyResult observe(double feature, double flight_hours) override;
  AnomalyResult last_result() const override { return last_; }
  const DetectorConfig& config() const override { return config_; }
  std::string serialize() const override;

  // The threshold in feature units once the baseline is complete.
  std::optional<double> threshold() const { return threshold_; }
  std::size_t exceedances() const;  // in the current window
  std::uint64_t samples_used() const { return samples_used_; }

 private:
  explicit DataDrivenDetector(DetectorConfig config);
  double signed_value(double feature) const { return config_.tail == Tail::kUpper ? feature : -feature; }

  DetectorConfig config_;
  std::vector<double> baseline_;  // in arrival order, feature units
  std::optional<double> threshold_;
  std::deque<double> recent_;                                // the last window_size values after the baseline
  std::shared_ptr<const std::vector<double>> series_level_;  // C_H(k) when decision_horizon > 0
  AnomalyResult last_;
  std::uint64_t samples_used_ = 0;
};

}  // namespace phm::anomaly
