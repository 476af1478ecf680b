// fleet_view.hpp: the operator's picture of the fleet, built from the durable topics.
//
// FleetView folds FeatureSample, AnomalyStatus, RulEstimate and ServiceStatus samples into one row
// per actuator and one row per service, and renders them as a table (sorted by urgency: lowest
// RUL first, detected before not detected) or as JSON. It does no I/O and knows no DDS entity.
#pragma once

#include "phm.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace phm::watch {

struct ActuatorRow {
  std::string actuator_id;
  double flight_hours = 0.0;
  std::optional<double> f1, fv;
  std::optional<double> confidence;
  bool detected = false;
  std::optional<double> rul_p05_h, rul_p50_h, rul_p95_h;
  bool rul_valid = false;
  std::chrono::steady_clock::time_point last_update{};
};

struct ServiceRow {
  std::string service, instance, host;
  phm_LifecycleState state = phm_UNCONFIGURED;
  uint64_t received = 0, rejected = 0, published = 0;
  std::string last_rejection;
  uint32_t pid = 0;
  double uptime_s = 0.0;
  std::chrono::steady_clock::time_point last_update{};
};

class FleetView {
 public:
  using Clock = std::chrono::steady_clock;

  void apply(const phm_FeatureSample& s, Clock::time_point now);
  void apply(const phm_AnomalyStatus& s, Clock::time_point now);
  void apply(const phm_RulEstimate& s, Clock::time_point now);
  void apply(const phm_ServiceStatus& s, Clock::time_point now);
  // A service whose instance was disposed or lost its writer (liveliness) is shown as gone.
  void remove_service(const std::string& service, const std::string& instance);

  // Rows sorted by urgency: valid RUL ascending, then detected, then the rest by id.
  std::vector<ActuatorRow> actuators_by_urgency() const;
  std::vector<ServiceRow> services() const;

  std::string render_table(Clock::time_point now) const;
  std::string render_services(Clock::time_point now) const;
  nlohmann::json to_json(Clock::time_point now) const;

 private:
  ActuatorRow& row(const char* actuator_id);
  std::map<std::string, ActuatorRow> actuators_;
  std::map<std::pair<std::string, std::string>, ServiceRow> services_;
};

}  // namespace phm::watch
