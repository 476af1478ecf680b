// fleet_view.cpp: see fleet_view.hpp.
#include "phm/watch/fleet_view.hpp"

#include "phm/common/urgency.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/common/json_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace phm::watch {

namespace {

std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

std::string fmt(const std::optional<double>& v, const char* format = "%.2f") {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

double age_s(std::chrono::steady_clock::time_point then, std::chrono::steady_clock::time_point now) {
  return std::chrono::duration<double>(now - then).count();
}

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

ActuatorRow& FleetView::row(const char* actuator_id) {
  const std::string id = actuator_id;
  ActuatorRow& r = actuators_[id];
  r.actuator_id = id;
  return r;
}

void FleetView::apply(const phm_FeatureSample& s, Clock::time_point now) {
  ActuatorRow& r = row(s.actuator_id);
  r.flight_hours = std::max(r.flight_hours, s.flight_hours);
  r.f1 = finite(s.f1);
  r.fv = finite(s.fv);
  r.last_update = now;
}

void FleetView::apply(const phm_AnomalyStatus& s, Clock::time_point now) {
  ActuatorRow& r = row(s.actuator_id);
  r.flight_hours = std::max(r.flight_hours, s.flight_hours);
  r.confidence = finite(s.confidence);
  r.detected = s.detected;
  r.last_update = now;
}

void FleetView::apply(const phm_RulEstimate& s, Clock::time_point now) {
  ActuatorRow& r = row(s.actuator_id);
  r.flight_hours = std::max(r.flight_hours, s.flight_hours);
  r.rul_valid = s.valid;
  r.rul_p05_h = finite(s.rul_p05_h);
  r.rul_p50_h = finite(s.rul_p50_h);
  r.rul_p95_h = finite(s.rul_p95_h);
  r.last_update = now;
}

void FleetView::apply(const phm_ServiceStatus& s, Clock::time_point now) {
  const auto key = std::make_pair(idl::get_string(s.service), idl::get_string(s.instance));
  ServiceRow& r = services_[key];
  r.service = key.first;
  r.instance = key.second;
  r.host = idl::get_string(s.host);
  r.state = s.state;
  r.received = s.received;
  r.rejected = s.rejected;
  r.published = s.published;
  r.last_rejection = idl::get_string(s.last_rejection);
  r.pid = s.pid;
  r.uptime_s = s.uptime_s;
  r.last_update = now;
}

void FleetView::remove_service(const std::string& service, const std::string& instance) {
  services_.erase(std::make_pair(service, instance));
}

std::vector<ActuatorRow> FleetView::actuators_by_urgency() const {
  std::vector<ActuatorRow> rows;
  for (const auto& [id, r] : actuators_) rows.push_back(r);
  auto rank = [](const ActuatorRow& r) { return urgency::rank(r.rul_valid, r.rul_p50_h, r.detected); };
  std::stable_sort(rows.begin(), rows.end(), [&](const ActuatorRow& a, const ActuatorRow& b) {
    const auto ra = rank(a), rb = rank(b);
    if (ra != rb) return ra < rb;
    return a.actuator_id < b.actuator_id;
  });
  return rows;
}

std::vector<ServiceRow> FleetView::services() const {
  std::vector<ServiceRow> rows;
  for (const auto& [k, r] : services_) rows.push_back(r);
  return rows;
}

std::string FleetView::render_table(Clock::time_point now) const {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %9s %8s %8s %6s %4s %9s %9s %9s %6s\n", "ACTUATOR", "FLIGHT_H", "F1_A", "FV",
                "CONF", "DET", "RUL05_H", "RUL50_H", "RUL95_H", "AGE_S");
  out << line;
  for (const ActuatorRow& r : actuators_by_urgency()) {
    std::snprintf(line, sizeof line, "%-12s %9.1f %8s %8s %6s %4s %9s %9s %9s %6.1f\n", r.actuator_id.c_str(),
                  r.flight_hours, fmt(r.f1).c_str(), fmt(r.fv, "%.4f").c_str(), fmt(r.confidence, "%.3f").c_str(),
                  r.detected ? "YES" : "no", r.rul_valid ? fmt(r.rul_p05_h, "%.0f").c_str() : "-",
                  r.rul_valid ? fmt(r.rul_p50_h, "%.0f").c_str() : "-",
                  r.rul_valid ? fmt(r.rul_p95_h, "%.0f").c_str() : "-", age_s(r.last_update, now));
    out << line;
  }
  return out.str();
}

std::string FleetView::render_services(Clock::time_point now) const {
  std::ostringstream out;
  char line[384];
  std::snprintf(line, sizeof line, "%-16s %-14s %-12s %8s %10s %9s %10s %6s  %s\n", "SERVICE", "INSTANCE", "STATE",
                "PID", "RECEIVED", "REJECTED", "PUBLISHED", "AGE_S", "LAST_REJECTION");
  out << line;
  for (const ServiceRow& r : services()) {
    std::snprintf(line, sizeof line, "%-16s %-14s %-12s %8u %10llu %9llu %10llu %6.1f  %s\n", r.service.c_str(),
                  r.instance.c_str(), json_io::to_string(r.state), r.pid, static_cast<unsigned long long>(r.received),
                  static_cast<unsigned long long>(r.rejected), static_cast<unsigned long long>(r.published),
                  age_s(r.last_update, now), r.last_rejection.c_str());
    out << line;
  }
  return out.str();
}

nlohmann::json FleetView::to_json(Clock::time_point now) const {
  nlohmann::json j;
  j["actuators"] = nlohmann::json::array();
  for (const ActuatorRow& r : actuators_by_urgency()) {
    j["actuators"].push_back({{"actuator_id", r.actuator_id},
                              {"flight_hours", r.flight_hours},
                              {"f1", opt(r.f1)},
                              {"fv", opt(r.fv)},
                              {"confidence", opt(r.confidence)},
                              {"detected", r.detected},
                              {"rul_valid", r.rul_valid},
                              {"rul_p05_h", opt(r.rul_p05_h)},
                              {"rul_p50_h", opt(r.rul_p50_h)},
                              {"rul_p95_h", opt(r.rul_p95_h)},
                              {"age_s", age_s(r.last_update, now)}});
  }
  j["services"] = nlohmann::json::array();
  for (const ServiceRow& r : services()) {
    j["services"].push_back({{"service", r.service},
                             {"instance", r.instance},
                             {"state", json_io::to_string(r.state)},
                             {"pid", r.pid},
                             {"received", r.received},
                             {"rejected", r.rejected},
                             {"published", r.published},
                             {"last_rejection", r.last_rejection},
                             {"age_s", age_s(r.last_update, now)}});
  }
  return j;
}

}  // namespace phm::watch
