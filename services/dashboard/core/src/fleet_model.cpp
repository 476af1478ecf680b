// fleet_model.cpp: see fleet_model.hpp.
#include "phm/dashboard/fleet_model.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/common/input_checks.hpp"
#include "phm/common/json_io.hpp"
#include "phm/common/urgency.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace phm::dashboard {

namespace {

std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json num(const std::optional<double>& v) { return v ? num(*v) : nlohmann::json(nullptr); }

int64_t unix_ms(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
}
double age_s(Clock::time_point then, Clock::time_point now) {
  return std::max(0.0, std::chrono::duration<double>(now - then).count());
}

// Validates what every per-actuator sample carries; empty when acceptable. Ids follow the processing
// services' rule (phm/common/input_checks.hpp): they go into paths, JSON and metric labels.
std::string check_common(const std::string& actuator_id, double flight_hours) {
  if (auto refusal = checks::check_actuator_id(actuator_id, {})) return refusal->why;
  if (!std::isfinite(flight_hours) || flight_hours < 0.0) return "flight_hours not finite and >= 0";
  return {};
}

nlohmann::json feature_point_json(const FeaturePoint& p, const std::string& feature) {
  return nlohmann::json::array({p.test_id, p.flight_hours, num(feature_value(p, feature))});
}
nlohmann::json anomaly_point_json(const AnomalyPoint& p) {
  return nlohmann::json::array({p.test_id, p.flight_hours, num(p.confidence), p.detected});
}
nlohmann::json rul_point_json(const RulPoint& p) {
  return nlohmann::json::array(
      {p.test_id, p.flight_hours, num(p.p05_h), num(p.p50_h), num(p.p95_h), p.valid, num(p.eol_p50_h)});
}

// Prometheus number: the shortest text that reads back as the same double; NaN for none.
std::string prom(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

bool valid_actuator_id(std::string_view id) {
  return id.size() <= kMaxActuatorIdLength && !checks::check_actuator_id(id, {});
}

std::string dump_json(const nlohmann::json& j) {
  // Free text from the bus (hosts, rejection reasons) need not be UTF-8: replaced, never thrown on.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

const char* to_string(Health h) {
  switch (h) {
    case Health::kHealthy: return "healthy";
    case Health::kDetected: return "detected";
    case Health::kNearEndOfLife: return "near_end_of_life";
  }
  return "healthy";
}

const std::vector<std::string>& feature_names() {
  static const std::vector<std::string> names(feature::kFeatureNames.begin(), feature::kFeatureNames.end());
  return names;
}

std::optional<double> feature_value(const FeaturePoint& p, const std::string& name) {
  for (std::size_t i = 0; i < p.values.size(); ++i) {
    if (feature::kFeatureTable[i].name == name) return finite(p.values[i]);
  }
  return std::nullopt;
}

std::string escape_label(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '"')
      out += "\\\"";
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

Health ActuatorState::health(double near_eol_h) const {
  if (rul && rul->valid && std::isfinite(rul->p05_h) && rul->p05_h <= near_eol_h) return Health::kNearEndOfLife;
  if ((anomaly && anomaly->detected) || rul) return Health::kDetected;
  return Health::kHealthy;
}

std::string ActuatorState::displayed_feature() const {
  const auto& names = feature_names();
  for (const std::string* n : {&rul_feature, &anomaly_feature}) {
    if (std::find(names.begin(), names.end(), *n) != names.end()) return *n;
  }
  if (feature && feature_value(*feature, "fv")) return "fv";  // finite
  return "f1";
}

FleetModel::FleetModel(ModelOptions options) : options_(options) {}

ActuatorState* FleetModel::actuator(const std::string& id, double flight_hours, std::string& reason) {
  reason = check_common(id, flight_hours);
  if (!reason.empty()) return nullptr;
  auto it = actuators_.find(id);
  if (it == actuators_.end()) {
    if (actuators_.size() >= options_.max_actuators) {
      reason = "more than max_actuators (" + std::to_string(options_.max_actuators) + ") actuators";
      return nullptr;
    }
    it = actuators_.emplace(id, ActuatorState{}).first;
    it->second.actuator_id = id;
    if (auto s = surfaces_.find(id); s != surfaces_.end()) it->second.surface_id = s->second;
  }
  return &it->second;
}

template <typename P>
void FleetModel::push(std::deque<P>& series, const P& p) {
  series.push_back(p);
  while (series.size() > options_.history_size) series.pop_front();
}

Applied FleetModel::apply(const phm_FeatureSample& s, Clock::time_point now) {
  Applied out;
  ActuatorState* a = actuator(idl::get_string(s.actuator_id), s.flight_hours, out.reason);
  if (!a) return out;
  if (a->feature && s.test_id <= a->feature->test_id) {
    out.reason = "phm_feature: test id " + std::to_string(s.test_id) + " not after " +
                 std::to_string(a->feature->test_id);
    return out;
  }
  FeaturePoint p{s.test_id, s.flight_hours, {}};
  for (std::size_t i = 0; i < p.values.size(); ++i) p.values[i] = s.*feature::kSampleMembers[i];
  a->feature = p;
  a->flight_hours = std::max(a->flight_hours, s.flight_hours);
  a->last_update = now;
  push(a->features, p);
  out.accepted = true;
  const std::string shown = a->displayed_feature();
  out.event = {{"kind", "feature"},
               {"feature", shown},
               {"point", feature_point_json(p, shown)},
               {"row", row_json(*a, now)}};
  return out;
}

Applied FleetModel::apply(const phm_AnomalyStatus& s, Clock::time_point now) {
  Applied out;
  ActuatorState* a = actuator(idl::get_string(s.actuator_id), s.flight_hours, out.reason);
  if (!a) return out;
  if (!std::isfinite(s.confidence) || s.confidence < 0.0 || s.confidence > 1.0) {
    out.reason = "phm_anomaly: confidence not in [0, 1]";
    return out;
  }
  if (a->anomaly && s.test_id <= a->anomaly->test_id) {
    out.reason = "phm_anomaly: test id " + std::to_string(s.test_id) + " not after " +
                 std::to_string(a->anomaly->test_id);
    return out;
  }
  const AnomalyPoint p{s.test_id, s.flight_hours, s.confidence, s.detected};
  a->anomaly = p;
  if (s.detected && std::isfinite(s.detection_flight_hours)) a->detection_flight_hours = s.detection_flight_hours;
  a->detector = idl::get_string(s.detector);
  a->anomaly_feature = idl::get_string(s.feature);
  a->flight_hours = std::max(a->flight_hours, s.flight_hours);
  a->last_update = now;
  push(a->anomalies, p);
  out.accepted = true;
  out.event = {{"kind", "anomaly"}, {"point", anomaly_point_json(p)}, {"row", row_json(*a, now)}};
  return out;
}

Applied FleetModel::apply(const phm_RulEstimate& s, Clock::time_point now) {
  Applied out;
  ActuatorState* a = actuator(idl::get_string(s.actuator_id), s.flight_hours, out.reason);
  if (!a) return out;
  if (a->rul && s.test_id <= a->rul->test_id) {
    out.reason = "phm_rul: test id " + std::to_string(s.test_id) + " not after " + std::to_string(a->rul->test_id);
    return out;
  }
  if (s.valid && !(std::isfinite(s.rul_p05_h) && std::isfinite(s.rul_p50_h) && std::isfinite(s.rul_p95_h) &&
                   s.rul_p05_h <= s.rul_p50_h && s.rul_p50_h <= s.rul_p95_h)) {
    out.reason = "phm_rul: a valid estimate needs finite percentiles p05 <= p50 <= p95";
    return out;
  }
  const RulPoint p{s.test_id,  s.flight_hours, s.rul_p05_h, s.rul_p50_h, s.rul_p95_h, static_cast<bool>(s.valid),
                   s.eol_p50_h};
  a->rul = p;
  a->rul_feature = idl::get_string(s.feature);
  a->threshold = finite(s.threshold);
  a->flight_hours = std::max(a->flight_hours, s.flight_hours);
  a->last_update = now;
  push(a->ruls, p);
  out.accepted = true;
  out.event = {{"kind", "rul"}, {"point", rul_point_json(p)}, {"row", row_json(*a, now)}};
  return out;
}

Applied FleetModel::apply(const phm_ServiceStatus& s, Clock::time_point now) {
  Applied out;
  const auto key = std::make_pair(idl::get_string(s.service), idl::get_string(s.instance));
  if (key.first.empty()) {
    out.reason = "phm_service_status: empty service";
    return out;
  }
  auto it = services_.find(key);
  if (it == services_.end()) {
    if (services_.size() >= options_.max_services) {
      // Room for a live instance: evict the gone one heard from longest ago.
      auto oldest = services_.end();
      for (auto i = services_.begin(); i != services_.end(); ++i) {
        if (i->second.gone && (oldest == services_.end() || i->second.last_update < oldest->second.last_update))
          oldest = i;
      }
      if (oldest == services_.end()) {
        out.reason = "more than max_services (" + std::to_string(options_.max_services) + ") service instances";
        return out;
      }
      services_.erase(oldest);
    }
    it = services_.emplace(key, ServiceState{}).first;
  }
  ServiceState& r = it->second;
  r.service = key.first;
  r.instance = key.second;
  r.host = idl::get_string(s.host);
  r.state = s.state;
  r.gone = s.state == phm_FINALIZED;
  r.received = s.received;
  r.rejected = s.rejected;
  r.published = s.published;
  r.last_rejection = idl::get_string(s.last_rejection);
  r.pid = s.pid;
  r.uptime_s = s.uptime_s;
  r.last_update = now;
  out.accepted = true;
  out.event = {{"kind", "service"}, {"service", service_json(r, now)}};
  return out;
}

Applied FleetModel::apply(const phm_TestCommand& s, Clock::time_point) {
  Applied out;
  const std::string surface = idl::get_string(s.surface_id);
  if (surface.empty()) {
    out.reason = "phm_test_command: empty surface_id";
    return out;
  }
  for (const std::string& id : {idl::get_string(s.monitored_actuator), idl::get_string(s.opposing_actuator)}) {
    if (!valid_actuator_id(id)) continue;
    // Bounded like the actuators: a command names at most two, and only known or new ones within the limit.
    if (surfaces_.size() >= options_.max_actuators && !surfaces_.count(id)) continue;
    surfaces_[id] = surface;
    if (auto a = actuators_.find(id); a != actuators_.end()) a->second.surface_id = surface;
  }
  out.accepted = true;  // no event: the surface shows with the actuator's next update
  return out;
}

Applied FleetModel::service_gone(const std::string& service, const std::string& instance, Clock::time_point now) {
  Applied out;
  auto it = services_.find({service, instance});
  if (it == services_.end()) return out;
  it->second.gone = true;
  it->second.last_update = now;
  out.accepted = true;
  out.event = {{"kind", "service"}, {"service", service_json(it->second, now)}};
  return out;
}

std::vector<const ActuatorState*> FleetModel::actuators_by_urgency() const {
  std::vector<const ActuatorState*> rows;
  rows.reserve(actuators_.size());
  for (const auto& [id, a] : actuators_) rows.push_back(&a);
  // phm-watch's order (phm/common/urgency.hpp).
  auto rank = [](const ActuatorState* a) {
    return urgency::rank(a->rul && a->rul->valid, a->rul ? finite(a->rul->p50_h) : std::nullopt,
                         a->anomaly && a->anomaly->detected);
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const ActuatorState* x, const ActuatorState* y) {
    const auto rx = rank(x), ry = rank(y);
    if (rx != ry) return rx < ry;
    return x->actuator_id < y->actuator_id;
  });
  return rows;
}

const ActuatorState* FleetModel::find(const std::string& actuator_id) const {
  auto it = actuators_.find(actuator_id);
  return it == actuators_.end() ? nullptr : &it->second;
}

bool FleetModel::service_up(const ServiceState& s, Clock::time_point now) const {
  return !s.gone && s.state == phm_ACTIVE && age_s(s.last_update, now) <= options_.service_stale_s;
}

nlohmann::json FleetModel::row_json(const ActuatorState& a, Clock::time_point now) const {
  const bool valid = a.rul && a.rul->valid;
  const std::string shown = a.displayed_feature();
  return {{"actuator_id", a.actuator_id},
          {"surface_id", a.surface_id.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.surface_id)},
          {"state", to_string(a.health(options_.near_eol_h))},
          {"flight_hours", a.flight_hours},
          {"confidence", a.anomaly ? num(a.anomaly->confidence) : nlohmann::json(nullptr)},
          {"detected", a.anomaly && a.anomaly->detected},
          {"detection_flight_hours", num(a.detection_flight_hours)},
          {"detector", a.detector},
          {"rul_valid", valid},
          {"rul_p05_h", valid ? num(a.rul->p05_h) : nlohmann::json(nullptr)},
          {"rul_p50_h", valid ? num(a.rul->p50_h) : nlohmann::json(nullptr)},
          {"rul_p95_h", valid ? num(a.rul->p95_h) : nlohmann::json(nullptr)},
          {"eol_p50_h", valid ? num(a.rul->eol_p50_h) : nlohmann::json(nullptr)},
          {"feature", shown},
          {"feature_value", a.feature ? num(feature_value(*a.feature, shown)) : nlohmann::json(nullptr)},
          {"threshold", num(a.threshold)},
          {"last_test_id", std::max({a.feature ? a.feature->test_id : 0, a.anomaly ? a.anomaly->test_id : 0,
                                     a.rul ? a.rul->test_id : 0})},
          {"last_update_unix_ms", unix_ms(a.last_update)},
          {"age_s", age_s(a.last_update, now)}};
}

nlohmann::json FleetModel::service_json(const ServiceState& s, Clock::time_point now) const {
  return {{"service", s.service},
          {"instance", s.instance},
          {"host", s.host},
          {"state", json_io::to_string(s.state)},
          {"up", service_up(s, now)},
          {"gone", s.gone},
          {"pid", s.pid},
          {"received", s.received},
          {"rejected", s.rejected},
          {"published", s.published},
          {"last_rejection", s.last_rejection},
          {"uptime_s", s.uptime_s},
          {"last_update_unix_ms", unix_ms(s.last_update)},
          {"age_s", age_s(s.last_update, now)}};
}

nlohmann::json FleetModel::fleet_json(Clock::time_point now) const {
  nlohmann::json j;
  j["now_unix_ms"] = unix_ms(now);
  j["near_eol_h"] = options_.near_eol_h;
  j["actuators"] = nlohmann::json::array();
  for (const ActuatorState* a : actuators_by_urgency()) j["actuators"].push_back(row_json(*a, now));
  j["services"] = nlohmann::json::array();
  for (const auto& [k, s] : services_) j["services"].push_back(service_json(s, now));
  return j;
}

std::optional<nlohmann::json> FleetModel::actuator_json(const std::string& actuator_id, Clock::time_point now,
                                                        const std::string& feature, std::size_t max_points) const {
  const ActuatorState* a = find(actuator_id);
  if (!a) return std::nullopt;
  const std::string shown = feature.empty() ? a->displayed_feature() : feature;
  auto tail = [max_points](const auto& series, auto&& to_json) {
    nlohmann::json rows = nlohmann::json::array();
    const std::size_t skip = series.size() > max_points ? series.size() - max_points : 0;
    for (std::size_t i = skip; i < series.size(); ++i) rows.push_back(to_json(series[i]));
    return rows;
  };
  nlohmann::json j;
  j["now_unix_ms"] = unix_ms(now);
  j["row"] = row_json(*a, now);
  j["history_size"] = options_.history_size;
  j["feature"] = {{"name", shown},
                  {"threshold", num(a->threshold)},
                  {"columns", {"test_id", "flight_hours", "value"}},
                  {"rows", tail(a->features, [&](const FeaturePoint& p) { return feature_point_json(p, shown); })}};
  j["anomaly"] = {{"columns", {"test_id", "flight_hours", "confidence", "detected"}},
                  {"rows", tail(a->anomalies, anomaly_point_json)}};
  j["rul"] = {{"columns", {"test_id", "flight_hours", "rul_p05_h", "rul_p50_h", "rul_p95_h", "valid", "eol_p50_h"}},
              {"rows", tail(a->ruls, rul_point_json)}};
  return j;
}

std::string FleetModel::metrics_text(Clock::time_point now, const HttpStats& http) const {
  std::ostringstream o;
  auto family = [&](const char* name, const char* type, const char* help) {
    o << "# HELP " << name << ' ' << help << '\n' << "# TYPE " << name << ' ' << type << '\n';
  };
  auto svc_labels = [](const ServiceState& s) {
    return "{service=\"" + escape_label(s.service) + "\",instance=\"" + escape_label(s.instance) + "\"}";
  };
  family("phm_service_up", "gauge", "1 when the instance is ACTIVE and its last heartbeat is recent, else 0");
  for (const auto& [k, s] : services_)
    o << "phm_service_up" << svc_labels(s) << ' ' << (service_up(s, now) ? 1 : 0) << '\n';
  family("phm_service_received_total", "counter", "Input samples the instance received (its heartbeat)");
  for (const auto& [k, s] : services_) o << "phm_service_received_total" << svc_labels(s) << ' ' << s.received << '\n';
  family("phm_service_rejected_total", "counter", "Input samples the instance rejected (its heartbeat)");
  for (const auto& [k, s] : services_) o << "phm_service_rejected_total" << svc_labels(s) << ' ' << s.rejected << '\n';
  family("phm_service_published_total", "counter", "Output samples the instance published (its heartbeat)");
  for (const auto& [k, s] : services_)
    o << "phm_service_published_total" << svc_labels(s) << ' ' << s.published << '\n';
  family("phm_service_heartbeat_age_seconds", "gauge", "Seconds since the instance's last heartbeat");
  for (const auto& [k, s] : services_)
    o << "phm_service_heartbeat_age_seconds" << svc_labels(s) << ' ' << prom(age_s(s.last_update, now)) << '\n';

  const auto rows = actuators_by_urgency();
  auto act = [](const ActuatorState* a) { return "actuator=\"" + escape_label(a->actuator_id) + "\""; };
  // Prometheus names carry base units: flight hours are exposed as seconds of operation (x 3600).
  auto secs = [](double h) { return prom(h * 3600.0); };
  family("phm_actuator_rul_seconds", "gauge",
         "Latest valid RUL percentile (5, 50, 95): operating time left, seconds (flight hours x 3600)");
  for (const ActuatorState* a : rows) {
    if (!(a->rul && a->rul->valid)) continue;
    o << "phm_actuator_rul_seconds{" << act(a) << ",percentile=\"5\"} " << secs(a->rul->p05_h) << '\n';
    o << "phm_actuator_rul_seconds{" << act(a) << ",percentile=\"50\"} " << secs(a->rul->p50_h) << '\n';
    o << "phm_actuator_rul_seconds{" << act(a) << ",percentile=\"95\"} " << secs(a->rul->p95_h) << '\n';
  }
  family(
      "phm_actuator_end_of_life_operating_seconds", "gauge",
      "Latest valid projected end of life (median): the actuator's operating time then, seconds (flight hours x 3600)");
  for (const ActuatorState* a : rows) {
    if (a->rul && a->rul->valid && std::isfinite(a->rul->eol_p50_h))
      o << "phm_actuator_end_of_life_operating_seconds{" << act(a) << "} " << secs(a->rul->eol_p50_h) << '\n';
  }
  family("phm_actuator_rul_valid", "gauge", "1 when the latest RUL estimate is valid");
  for (const ActuatorState* a : rows)
    o << "phm_actuator_rul_valid{" << act(a) << "} " << (a->rul && a->rul->valid ? 1 : 0) << '\n';
  family("phm_actuator_anomaly_confidence", "gauge", "Latest anomaly confidence in [0, 1]");
  for (const ActuatorState* a : rows) {
    if (a->anomaly) o << "phm_actuator_anomaly_confidence{" << act(a) << "} " << prom(a->anomaly->confidence) << '\n';
  }
  family("phm_actuator_detected", "gauge", "1 once the detector has declared a fault");
  for (const ActuatorState* a : rows)
    o << "phm_actuator_detected{" << act(a) << "} " << (a->anomaly && a->anomaly->detected ? 1 : 0) << '\n';
  family("phm_actuator_operating_seconds", "gauge",
         "Operating time at the actuator's latest sample, seconds (flight hours x 3600)");
  for (const ActuatorState* a : rows)
    o << "phm_actuator_operating_seconds{" << act(a) << "} " << secs(a->flight_hours) << '\n';
  family("phm_actuator_last_update_age_seconds", "gauge", "Seconds since the actuator's latest sample arrived");
  for (const ActuatorState* a : rows)
    o << "phm_actuator_last_update_age_seconds{" << act(a) << "} " << prom(age_s(a->last_update, now)) << '\n';

  family("phm_dashboard_http_responses_total", "counter", "HTTP responses of the dashboard by status code");
  for (const auto& [code, n] : http.responses_by_status)
    o << "phm_dashboard_http_responses_total{code=\"" << code << "\"} " << n << '\n';
  family("phm_dashboard_sse_clients", "gauge", "Open live (Server-Sent Events) connections");
  o << "phm_dashboard_sse_clients " << http.sse_clients << '\n';
  family("phm_dashboard_sse_clients_dropped_total", "counter",
         "Live connections closed because their bounded queue was full");
  o << "phm_dashboard_sse_clients_dropped_total " << http.sse_clients_dropped << '\n';
  family("phm_dashboard_sse_clients_refused_total", "counter", "Live connections refused at max_sse_clients");
  o << "phm_dashboard_sse_clients_refused_total " << http.sse_clients_refused << '\n';
  family("phm_dashboard_events_published_total", "counter", "Live updates queued to the open connections");
  o << "phm_dashboard_events_published_total " << http.events_published << '\n';
  return o.str();
}

}  // namespace phm::dashboard
