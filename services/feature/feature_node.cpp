// feature_node.cpp: see feature_node.hpp.
#include "feature_node.hpp"

#include "phm/common/idl_util.hpp"

namespace phm::feature {

namespace {
constexpr const char* kNs = "feature";
constexpr const char* kTrackerKey = "test_id_tracker";
}  // namespace

FeatureNodeConfig FeatureNodeConfig::from_json(const nlohmann::json& c) {
  using service::config_value;
  FeatureNodeConfig out;
  out.limits.min_samples = config_value<std::size_t>(c, "min_samples", out.limits.min_samples);
  out.limits.max_samples = config_value<std::size_t>(c, "max_samples", out.limits.max_samples);
  out.limits.allowed_actuators = config_value<std::vector<std::string>>(c, "allowed_actuators", {});
  out.limits.max_tracked_actuators = config_value<std::size_t>(c, "max_tracked_actuators", out.limits.max_tracked_actuators);
  out.options.v_off_v = config_value<double>(c, "v_off_v", out.options.v_off_v);
  out.options.min_cycles = config_value<double>(c, "min_cycles", out.options.min_cycles);
  out.state_dir = config_value<std::string>(c, "state_dir", "");
  if (out.limits.min_samples < 2 || out.limits.min_samples > out.limits.max_samples) {
    throw service::ConfigError("min_samples must be at least 2 and at most max_samples");
  }
  if (!(out.options.v_off_v > 0.0)) throw service::ConfigError("v_off_v must be positive");
  return out;
}

FeatureNode::FeatureNode(service::ServiceRuntime& runtime, FeatureNodeConfig config)
    : rt_(runtime),
      config_(std::move(config)),
      tracker_(config_.limits.max_tracked_actuators),
      started_(dds_time()),
      windows_(runtime.participant()),
      features_(runtime.participant()) {
  if (!config_.state_dir.empty()) {
    store_ = std::make_unique<state::StateStore>(std::filesystem::path(config_.state_dir) / "feature.db");
    if (auto saved = store_->get(kNs, kTrackerKey)) {
      Result<TestIdTracker> restored = TestIdTracker::from_json(*saved);
      if (!restored) throw std::runtime_error("state store holds a corrupt test-id tracker: " + restored.error);
      tracker_ = std::move(*restored.value);
      spdlog::info("restored test-id history of {} actuators", tracker_.size());
    }
  }
  rt_.on_trigger(windows_.condition(), [this] {
    windows_.reader().take_batch([this](const phm_PhaseCurrentWindow& s, const dds_sample_info_t& info) { on_window(s, info); });
  });
}

void FeatureNode::reject(const std::string& actuator, const Rejection& r) {
  const std::string reason = std::string(to_string(r.reason)) + ": " + r.message;
  rt_.count_rejected(reason);
  log_.warn(std::string(to_string(r.reason)), "rejected window of '" + actuator + "': " + reason);
}

void FeatureNode::persist() {
  if (store_) store_->put(kNs, kTrackerKey, tracker_.to_json());
}

void FeatureNode::on_window(const phm_PhaseCurrentWindow& s, const dds_sample_info_t& info) {
  rt_.count_received();
  const std::string actuator = idl::get_string(s.actuator_id);
  // A window written before this process started and already accounted for is a transient-local
  // replay after a restart, not bad input: skip it silently.
  const auto last = tracker_.last_test_id(actuator);
  if (info.source_timestamp < started_ && last && s.test_id <= *last) return;
  // Only windows in which the actuator was monitored form its feature series (§4).
  if (s.role != phm_ROLE_MONITORED) return;

  WindowView w;
  w.actuator_id = actuator;
  w.test_id = s.test_id;
  w.flight_hours = s.flight_hours;
  w.sample_rate_hz = s.sample_rate_hz;
  w.i_a = idl::view(s.i_a);
  w.i_b = idl::view(s.i_b);
  w.i_c = idl::view(s.i_c);
  w.v_a = idl::view(s.v_a);
  w.v_b = idl::view(s.v_b);
  w.v_c = idl::view(s.v_c);
  w.ihat_a = idl::view(s.ihat_a);
  w.ihat_b = idl::view(s.ihat_b);
  w.ihat_c = idl::view(s.ihat_c);
  if (auto rejection = validate_and_track(w, config_.limits, tracker_)) {
    reject(actuator, *rejection);
    return;
  }
  const Features f = compute_features(w, config_.options);
  phm_FeatureSample out{};
  idl::set_string(out.actuator_id, actuator);
  out.test_id = s.test_id;
  out.flight_hours = s.flight_hours;
  out.f1 = f.f1;
  out.f2 = f.f2;
  out.f3 = f.f3;
  out.fv = f.fv;
  out.i_neg_a = f.i_neg_a;
  out.i_pos_a = f.i_pos_a;
  out.neg_seq_ratio = f.neg_seq_ratio;
  out.z_neg_ohm = f.z_neg_ohm;
  // Publish, then record: a crash in between re-publishes the feature after the restart (the
  // anomaly service drops the duplicate by test id); recording first could lose it.
  service::publish_output(rt_, features_, out);
  rt_.count_published();
  persist();
}

}  // namespace phm::feature
