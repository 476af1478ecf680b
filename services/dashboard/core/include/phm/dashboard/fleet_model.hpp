// fleet_model.hpp: the fleet dashboard's model of the fleet, built from the durable topics.
//
// FleetModel folds FeatureSample, AnomalyStatus, RulEstimate, ServiceStatus and TestCommand samples
// (the last only for the actuator -> surface map) into one row per actuator, a bounded history of
// each actuator's feature, anomaly confidence and RUL percentiles, and one row per service instance.
// Out of it come the fleet table (sorted by urgency as phm-watch sorts it), an actuator's history,
// the live update that follows each accepted sample, all as JSON, and the Prometheus text exposition.
// It does no I/O and knows no DDS entity nor HTTP; times are passed in. Not thread-safe: the node
// serialises access.
#pragma once

#include "phm.h"
#include "phm/feature/feature_sample.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace phm::dashboard {

using Clock = std::chrono::system_clock;  // wall time: the page shows ages computed in the browser

struct ModelOptions {
  std::size_t history_size = 2048;   // points kept per actuator and series (feature, anomaly, RUL)
  std::size_t max_actuators = 1024;  // actuators beyond are rejected (memory bound)
  std::size_t max_services = 256;    // service instances kept; the oldest gone one is evicted first
  double near_eol_h = 50.0;          // "near end of life" once a valid RUL's 5 % percentile is below this
  double service_stale_s = 5.0;      // a service without a heartbeat for this long is not up
};

// The health states a person reads on the fleet page.
enum class Health { kHealthy, kDetected, kNearEndOfLife };
const char* to_string(Health h);

struct FeaturePoint {
  uint64_t test_id = 0;
  double flight_hours = 0.0;
  std::array<double, feature::kFeatureTable.size()> values{};  // in feature::kFeatureTable's order
};
struct AnomalyPoint {
  uint64_t test_id = 0;
  double flight_hours = 0.0;
  double confidence = 0.0;
  bool detected = false;
};
struct RulPoint {
  uint64_t test_id = 0;
  double flight_hours = 0.0;
  double p05_h, p50_h, p95_h;
  bool valid = false;
  double eol_p50_h;
};

struct ActuatorState {
  std::string actuator_id;
  std::string surface_id;  // from the test commands; empty until one named this actuator
  double flight_hours = 0.0;
  std::optional<FeaturePoint> feature;
  std::optional<AnomalyPoint> anomaly;
  std::optional<double> detection_flight_hours;
  std::string detector, anomaly_feature;
  std::optional<RulPoint> rul;
  std::string rul_feature;
  std::optional<double> threshold;
  Clock::time_point last_update{};
  std::deque<FeaturePoint> features;
  std::deque<AnomalyPoint> anomalies;
  std::deque<RulPoint> ruls;

  Health health(double near_eol_h) const;
  // The feature the page plots: the prognosis's, else the detector's, else fv when fitted, else f1.
  std::string displayed_feature() const;
};

struct ServiceState {
  std::string service, instance, host;
  phm_LifecycleState state = phm_UNCONFIGURED;
  bool gone = false;  // FINALIZED heartbeat, disposed instance or lost writer
  uint64_t received = 0, rejected = 0, published = 0;
  std::string last_rejection;
  uint32_t pid = 0;
  double uptime_s = 0.0;
  Clock::time_point last_update{};
};

// What the dashboard itself counts over HTTP, for /metrics.
struct HttpStats {
  std::map<int, uint64_t> responses_by_status;
  std::size_t sse_clients = 0;
  uint64_t sse_clients_dropped = 0;  // disconnected because their queue was full
  uint64_t sse_clients_refused = 0;  // refused because max_sse_clients were connected
  uint64_t events_published = 0;
};

// The outcome of one sample: accepted (with the live update to send), or rejected with a reason.
struct Applied {
  bool accepted = false;
  std::string reason;    // why it was rejected
  nlohmann::json event;  // the live update, when accepted and something a page shows changed
};

class FleetModel {
 public:
  explicit FleetModel(ModelOptions options = {});

  Applied apply(const phm_FeatureSample& s, Clock::time_point now);
  Applied apply(const phm_AnomalyStatus& s, Clock::time_point now);
  Applied apply(const phm_RulEstimate& s, Clock::time_point now);
  Applied apply(const phm_ServiceStatus& s, Clock::time_point now);
  // Maps the command's two actuators to its surface (shown once known; no row is created by it).
  Applied apply(const phm_TestCommand& s, Clock::time_point now);
  // The instance was disposed or lost its writer: kept, shown as not up.
  Applied service_gone(const std::string& service, const std::string& instance, Clock::time_point now);

  // Rows sorted by urgency: valid RUL ascending (median), then detected, then the rest, each by id.
  std::vector<const ActuatorState*> actuators_by_urgency() const;
  const ActuatorState* find(const std::string& actuator_id) const;
  std::size_t actuator_count() const { return actuators_.size(); }

  // {"now_unix_ms", "actuators": [row...], "services": [row...]}
  nlohmann::json fleet_json(Clock::time_point now) const;
  // The actuator's row and its bounded histories; `feature` selects the plotted feature (empty: the
  // displayed one), `max_points` keeps the newest points of each series. nullopt: unknown actuator.
  std::optional<nlohmann::json> actuator_json(const std::string& actuator_id, Clock::time_point now,
                                              const std::string& feature = "", std::size_t max_points = SIZE_MAX) const;
  // The Prometheus text exposition (version 0.0.4).
  std::string metrics_text(Clock::time_point now, const HttpStats& http) const;

  nlohmann::json row_json(const ActuatorState& a, Clock::time_point now) const;
  nlohmann::json service_json(const ServiceState& s, Clock::time_point now) const;
  bool service_up(const ServiceState& s, Clock::time_point now) const;

  const ModelOptions& options() const { return options_; }

 private:
  // The actuator's state, created if there is room; nullptr (with `reason`) when not.
  ActuatorState* actuator(const std::string& id, double flight_hours, std::string& reason);
  template <typename P>
  void push(std::deque<P>& series, const P& p);

  ModelOptions options_;
  std::map<std::string, ActuatorState> actuators_;
  std::map<std::pair<std::string, std::string>, ServiceState> services_;
  std::map<std::string, std::string> surfaces_;  // actuator -> surface, from the test commands
};

// The names of the features a FeatureSample carries (feature::kFeatureTable).
const std::vector<std::string>& feature_names();
std::optional<double> feature_value(const FeaturePoint& p, const std::string& name);

// The longest actuator id a bounded IDL id holds (idl/phm.idl, string<kMaxIdLength>).
inline constexpr std::size_t kMaxActuatorIdLength = 64;
// An actuator id the dashboard accepts, on the bus and in a path: 1 to 64 printable ASCII characters
// without space (the processing services' rule, phm/common/input_checks.hpp).
bool valid_actuator_id(std::string_view id);

// nlohmann::json::dump that replaces invalid UTF-8 instead of throwing.
std::string dump_json(const nlohmann::json& j);

// Escapes a Prometheus label value (backslash, double quote, line feed).
std::string escape_label(const std::string& value);

}  // namespace phm::dashboard
