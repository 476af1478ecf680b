// prognostics_node.hpp: phm-prognostics: phm_feature and phm_anomaly in, phm_rul out (§6).
//
// Per actuator it keeps the recent feature history; when the anomaly service declares a detection
// it starts a Prognoser (phm_prognostics_core) on that history and, after every later feature,
// publishes the RUL percentiles. History, prognoser state (particles, weights, generator) and the
// processed test ids are written in one transaction per sample, so a restarted service continues
// the same output sequence.
#pragma once

#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/prognostics/prognoser.hpp"

#include <deque>
#include <map>
#include <memory>
#include <optional>

namespace phm::prognostics {

struct PrognosticsNodeConfig {
  PrognoserConfig prognoser;
  std::string feature = "fv";  // the §4.1 selection on our plant (docs/services/feature.md)
  std::size_t history_size = 200;  // features kept per actuator before detection
  std::string state_dir;
  static PrognosticsNodeConfig from_json(const nlohmann::json& config);  // throws service::ConfigError
};

class PrognosticsNode {
 public:
  PrognosticsNode(service::ServiceRuntime& runtime, PrognosticsNodeConfig config);

 private:
  struct Track {
    std::deque<FeatureSample> history;
    std::deque<uint64_t> history_ids;
    std::optional<Prognoser> prognoser;  // set from detection on
    uint64_t detected_at_test = 0;
    uint64_t last_test_id = 0;
    // A detection for a test whose feature has not arrived yet (the two topics are independent):
    // the prognosis starts when the history reaches it.
    std::optional<uint64_t> pending_detection;
  };
  void on_feature(const phm_FeatureSample& s);
  void on_anomaly(const phm_AnomalyStatus& s);
  void start(const std::string& actuator, Track& t, uint64_t detection_test_id);
  void publish(const std::string& actuator, const Track& t, uint64_t test_id, double flight_hours);
  void save(const std::string& actuator, const Track& t, std::optional<uint64_t> processed_test);
  void reject(const std::string& actuator, const std::string& key, const std::string& why);
  Track& track(const std::string& actuator);

  service::ServiceRuntime& rt_;
  PrognosticsNodeConfig config_;
  std::unique_ptr<state::StateStore> store_;
  std::map<std::string, Track> tracks_;
  service::RateLimitedLog log_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Subscription<phm_AnomalyStatus> anomaly_;
  dds::Publisher<phm_RulEstimate> rul_;
};

}  // namespace phm::prognostics
