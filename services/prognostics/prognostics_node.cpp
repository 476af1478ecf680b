// prognostics_node.cpp: see prognostics_node.hpp.
#include "prognostics_node.hpp"

#include "phm/common/feature_field.hpp"
#include "phm/common/idl_util.hpp"

#include <cmath>

namespace phm::prognostics {

namespace {
constexpr const char* kNs = "prognostics";
constexpr const char* kNsFeature = "prognostics/feature";
constexpr std::size_t kMaxActuators = 4096;

// Failure threshold per feature: its mean value at the end-of-life fault ratio W_f = 0.6 in our plant
// model (as the paper's 24 A was in its own), measured by
//   phm-feature-analysis --levels 15 --seeds 40 --seed 1   (docs/services/feature.md)
std::optional<double> default_threshold(const std::string& feature) {
  if (feature == "f1") return 11.50;
  if (feature == "f2") return 0.543;
  if (feature == "f3") return 0.660;
  if (feature == "fv") return 0.0234;
  if (feature == "i_neg") return 0.685;
  if (feature == "neg_seq_ratio") return 0.0440;
  if (feature == "z_neg") return 10.32;
  return std::nullopt;
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}
}  // namespace

PrognosticsNodeConfig PrognosticsNodeConfig::from_json(const nlohmann::json& c) {
  PrognosticsNodeConfig out;
  out.feature = service::config_value<std::string>(c, "feature", out.feature);
  out.history_size = service::config_value<std::size_t>(c, "history_size", out.history_size);
  out.state_dir = service::config_value<std::string>(c, "state_dir", "");
  if (c.contains("prognoser")) {
    ConfigParseResult p = parse_prognoser_config(c.at("prognoser"));
    if (!p.config) throw service::ConfigError("prognoser: " + p.error);
    out.prognoser = *p.config;
  }
  const bool zone_given = c.contains("prognoser") && (c.at("prognoser").contains("hazard_lower") || c.at("prognoser").contains("hazard_upper"));
  if (c.contains("threshold")) {
    out.prognoser.with_threshold(service::config_value<double>(c, "threshold", 0.0));
  } else if (!zone_given) {
    const auto t = default_threshold(out.feature);
    if (!t) throw service::ConfigError("no default threshold for feature '" + out.feature + "': set 'threshold'");
    out.prognoser.with_threshold(*t);
  }
  if (auto err = out.prognoser.validate()) throw service::ConfigError("prognoser: " + *err);
  phm_FeatureSample probe{};
  if (!idl::feature_field(probe, out.feature)) throw service::ConfigError("unknown feature '" + out.feature + "'");
  if (out.history_size < out.prognoser.min_fit_points) {
    throw service::ConfigError("history_size must be at least prognoser.min_fit_points");
  }
  return out;
}

PrognosticsNode::PrognosticsNode(service::ServiceRuntime& runtime, PrognosticsNodeConfig config)
    : rt_(runtime),
      config_(std::move(config)),
      features_(runtime.participant()),
      anomaly_(runtime.participant()),
      rul_(runtime.participant()) {
  if (!config_.state_dir.empty()) {
    store_ = std::make_unique<state::StateStore>(std::filesystem::path(config_.state_dir) / "prognostics.db");
    for (const auto& [actuator, blob] : store_->list(kNs)) {
      const nlohmann::json j = nlohmann::json::parse(blob);
      Track t;
      for (const auto& h : j.at("history")) {
        t.history.push_back(FeatureSample{std::strtod(h.at(0).get<std::string>().c_str(), nullptr),
                                          std::strtod(h.at(1).get<std::string>().c_str(), nullptr)});
        t.history_ids.push_back(h.at(2).get<uint64_t>());
      }
      t.detected_at_test = j.at("detected_at_test").get<uint64_t>();
      if (j.contains("pending_detection") && !j.at("pending_detection").is_null()) {
        t.pending_detection = j.at("pending_detection").get<uint64_t>();
      }
      t.last_test_id = j.at("last_test_id").get<uint64_t>();
      if (!j.at("prognoser").is_null()) {
        std::string err;
        t.prognoser = Prognoser::deserialize(j.at("prognoser").get<std::string>(), &err);
        if (!t.prognoser) throw std::runtime_error("state store: corrupt prognoser of '" + actuator + "': " + err);
      }
      tracks_.emplace(actuator, std::move(t));
    }
    if (!tracks_.empty()) spdlog::info("restored {} actuators", tracks_.size());
  }
  rt_.on_trigger(features_.condition(), [this] {
    features_.reader().take_each([this](const phm_FeatureSample& s, const dds_sample_info_t&) { on_feature(s); });
  });
  rt_.on_trigger(anomaly_.condition(), [this] {
    anomaly_.reader().take_each([this](const phm_AnomalyStatus& s, const dds_sample_info_t&) { on_anomaly(s); });
  });
}

void PrognosticsNode::reject(const std::string& actuator, const std::string& key, const std::string& why) {
  rt_.count_rejected(key + ": " + why);
  log_.warn(key, "rejected sample of '" + actuator + "': " + key + ": " + why);
}

PrognosticsNode::Track& PrognosticsNode::track(const std::string& actuator) { return tracks_[actuator]; }

void PrognosticsNode::save(const std::string& actuator, const Track& t, std::optional<uint64_t> processed_test) {
  if (!store_) return;
  nlohmann::json j;
  j["history"] = nlohmann::json::array();
  for (std::size_t i = 0; i < t.history.size(); ++i) {
    j["history"].push_back({exact(t.history[i].flight_hours), exact(t.history[i].feature), t.history_ids[i]});
  }
  j["detected_at_test"] = t.detected_at_test;
  j["pending_detection"] = t.pending_detection ? nlohmann::json(*t.pending_detection) : nlohmann::json(nullptr);
  j["last_test_id"] = t.last_test_id;
  j["prognoser"] = t.prognoser ? nlohmann::json(t.prognoser->serialize()) : nlohmann::json(nullptr);
  store_->transaction([&] {
    store_->put(kNs, actuator, j.dump());
    if (processed_test) store_->mark_processed(kNsFeature, actuator, *processed_test);
  });
}

void PrognosticsNode::publish(const std::string& actuator, const Track& t, uint64_t test_id, double flight_hours) {
  const RulEstimate e = t.prognoser->predict();
  phm_RulEstimate out{};
  idl::set_string(out.actuator_id, actuator);
  out.test_id = test_id;
  out.flight_hours = flight_hours;
  out.valid = e.valid;
  out.rul_p05_h = e.valid ? e.rul_p05_h : idl::kNaN;
  out.rul_p50_h = e.valid ? e.rul_p50_h : idl::kNaN;
  out.rul_p95_h = e.valid ? e.rul_p95_h : idl::kNaN;
  out.eol_p50_h = e.valid ? e.eol_p50_h : idl::kNaN;
  out.model_a = e.a;
  out.model_b = e.b;
  out.model_c = e.c;
  out.model_d = e.d;
  out.threshold = e.threshold;
  idl::set_string(out.feature, config_.feature);
  rul_.write(out);
  rt_.count_published();
}

void PrognosticsNode::start(const std::string& actuator, Track& t, uint64_t detection_test_id) {
  t.prognoser.emplace(config_.prognoser);
  t.detected_at_test = detection_test_id;
  // History up to the detection initialises the filter; features already received after it (the
  // two topics are independent, so a feature can overtake the anomaly status) are observed and
  // published in order.
  std::vector<FeatureSample> before;
  for (std::size_t i = 0; i < t.history.size(); ++i) {
    if (t.history_ids[i] <= detection_test_id) before.push_back(t.history[i]);
  }
  t.prognoser->initialize(before);
  spdlog::info("'{}': fault declared at test {}, prognosis started on {} features", actuator, detection_test_id,
               before.size());
  publish(actuator, t, detection_test_id, before.empty() ? 0.0 : before.back().flight_hours);
  for (std::size_t i = 0; i < t.history.size(); ++i) {
    if (t.history_ids[i] > detection_test_id) {
      t.prognoser->observe(t.history[i].flight_hours, t.history[i].feature);
      publish(actuator, t, t.history_ids[i], t.history[i].flight_hours);
    }
  }
}

void PrognosticsNode::on_anomaly(const phm_AnomalyStatus& s) {
  rt_.count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (actuator.empty()) return reject(actuator, "empty_actuator_id", "no actuator id");
  if (!s.detected) return;
  auto it = tracks_.find(actuator);
  if (it == tracks_.end()) return reject(actuator, "unknown_actuator", "detection for an actuator without features");
  Track& t = it->second;
  if (t.prognoser || t.pending_detection) return;  // already started or waiting (latched detection, replay)
  if (t.last_test_id >= s.test_id) {
    start(actuator, t, s.test_id);
  } else {
    t.pending_detection = s.test_id;  // the feature of that test is still on its way
  }
  save(actuator, t, std::nullopt);
}

void PrognosticsNode::on_feature(const phm_FeatureSample& s) {
  rt_.count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  if (actuator.empty()) return reject(actuator, "empty_actuator_id", "no actuator id");
  if (store_ && store_->processed(kNsFeature, actuator, s.test_id)) return;  // replay: done already
  const double value = *idl::feature_field(s, config_.feature);
  if (!std::isfinite(value)) return reject(actuator, "non_finite_feature", config_.feature + " is not finite");
  if (!std::isfinite(s.flight_hours)) return reject(actuator, "bad_flight_hours", "flight hours not finite");
  if (tracks_.size() >= kMaxActuators && !tracks_.count(actuator)) {
    return reject(actuator, "too_many_actuators", "actuator table full");
  }
  Track& t = track(actuator);
  if (t.last_test_id != 0 && s.test_id <= t.last_test_id) {
    return reject(actuator, "out_of_order_test_id",
                  "test id " + std::to_string(s.test_id) + " after " + std::to_string(t.last_test_id));
  }
  if (!t.history.empty() && s.flight_hours <= t.history.back().flight_hours) {
    return reject(actuator, "time_went_backwards", "flight hours did not increase");
  }
  t.last_test_id = s.test_id;
  t.history.push_back(FeatureSample{s.flight_hours, value});
  t.history_ids.push_back(s.test_id);
  while (t.history.size() > config_.history_size) {
    t.history.pop_front();
    t.history_ids.pop_front();
  }
  if (!t.prognoser && t.pending_detection && s.test_id >= *t.pending_detection) {
    const uint64_t k = *t.pending_detection;
    t.pending_detection.reset();
    start(actuator, t, k);  // observes and publishes the history after k, this feature included
  } else if (t.prognoser) {
    const StepResult r = t.prognoser->observe(s.flight_hours, value);
    if (!r.accepted) {
      reject(actuator, std::string(to_string(r.reason)), "refused by the filter");
    } else {
      publish(actuator, t, s.test_id, s.flight_hours);
    }
  }
  save(actuator, t, s.test_id);
}

}  // namespace phm::prognostics
