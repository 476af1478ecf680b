// samples.hpp: IDL samples for the dashboard's tests, filled field by field.
#pragma once

#include "phm.h"

#include <cmath>
#include <cstring>
#include <string>

namespace phm::testing::samples {

template <std::size_t N>
void set(char (&dst)[N], const std::string& s) {
  std::memset(dst, 0, N);
  std::strncpy(dst, s.c_str(), N - 1);
}

inline phm_FeatureSample feature(const std::string& id, uint64_t test_id, double fh, double fv) {
  phm_FeatureSample s{};
  set(s.actuator_id, id);
  s.test_id = test_id;
  s.flight_hours = fh;
  s.f1 = 2.0 + 0.001 * static_cast<double>(test_id);
  s.f2 = 0.01;
  s.f3 = 0.02;
  s.fv = fv;
  s.i_neg_a = 0.1;
  s.i_pos_a = 3.0;
  s.neg_seq_ratio = 0.03;
  s.z_neg_ohm = 1.5;
  return s;
}

inline phm_AnomalyStatus anomaly(const std::string& id, uint64_t test_id, double fh, double confidence, bool detected,
                                 double detection_fh = NAN) {
  phm_AnomalyStatus s{};
  set(s.actuator_id, id);
  s.test_id = test_id;
  s.flight_hours = fh;
  s.confidence = confidence;
  s.detected = detected;
  s.detection_flight_hours = detection_fh;
  set(s.detector, "pf");
  set(s.feature, "fv");
  return s;
}

inline phm_RulEstimate rul(const std::string& id, uint64_t test_id, double fh, double p05, double p50, double p95,
                           bool valid = true) {
  phm_RulEstimate s{};
  set(s.actuator_id, id);
  s.test_id = test_id;
  s.flight_hours = fh;
  s.rul_p05_h = p05;
  s.rul_p50_h = p50;
  s.rul_p95_h = p95;
  s.valid = valid;
  s.eol_p50_h = fh + p50;
  s.threshold = 0.05;
  s.model_origin_h = 0.0;
  set(s.feature, "fv");
  return s;
}

inline phm_ServiceStatus status(const std::string& service, const std::string& instance, phm_LifecycleState state,
                                uint64_t received, uint64_t rejected, uint64_t published,
                                const std::string& last = "") {
  phm_ServiceStatus s{};
  set(s.service, service);
  set(s.instance, instance);
  s.state = state;
  s.received = received;
  s.rejected = rejected;
  s.published = published;
  set(s.last_rejection, last);
  s.pid = 4242;
  s.uptime_s = 12.0;
  set(s.host, "testhost");
  return s;
}

inline phm_TestCommand command(const std::string& surface, const std::string& monitored, const std::string& opposing,
                               uint64_t test_id) {
  phm_TestCommand s{};
  set(s.surface_id, surface);
  set(s.monitored_actuator, monitored);
  set(s.opposing_actuator, opposing);
  s.test_id = test_id;
  return s;
}

}  // namespace phm::testing::samples
