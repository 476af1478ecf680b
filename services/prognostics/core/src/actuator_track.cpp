// ActuatorTrack: see actuator_track.hpp.
#include "phm/prognostics/actuator_track.hpp"

#include "hex_float.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace phm::prognostics {

using detail::hex;
using detail::unhex;

std::string_view to_string(TrackReject r) noexcept {
  switch (r) {
    case TrackReject::kNone: return "none";
    case TrackReject::kNonFiniteFeature: return "non_finite_feature";
    case TrackReject::kBadFlightHours: return "bad_flight_hours";
    case TrackReject::kOutOfOrderTestId: return "out_of_order_test_id";
    case TrackReject::kTimeWentBackwards: return "time_went_backwards";
    case TrackReject::kFilterRefused: return "filter_refused";
  }
  return "unknown";
}

std::string_view to_string(ModelKind m) noexcept {
  switch (m) {
    case ModelKind::kPaper: return "paper";
    case ModelKind::kExposure: return "exposure";
  }
  return "unknown";
}

ActuatorTrack::ActuatorTrack(TrackConfig config) : config_(std::move(config)), streaming_(config_.history_size == 0) {
  clock_.winding_temp_c = config_.exposure.initial_winding_temp_c;
  // The start's variates, once per process (a lookup after the first track).
  if (!streaming_ && config_.history_table && !exposure_mode()) {
    Prognoser::prepare_history_start(config_.prognoser, config_.history_size);
  }
}

TrackResult ActuatorTrack::on_feature(std::uint64_t test_id, double flight_hours, double value) {
  TrackResult out;
  if (!std::isfinite(value)) {
    out.reject = TrackReject::kNonFiniteFeature;
    out.detail = "feature not finite";
  } else if (!std::isfinite(flight_hours) || flight_hours < 0.0) {
    out.reject = TrackReject::kBadFlightHours;
    out.detail = "flight hours not finite or negative";
  } else if (last_arrived_id_ != 0 && test_id <= last_arrived_id_) {
    out.reject = TrackReject::kOutOfOrderTestId;
    out.detail = "test id " + std::to_string(test_id) + " after " + std::to_string(last_arrived_id_);
  } else if (flight_hours < last_arrived_h_) {
    out.reject = TrackReject::kTimeWentBackwards;
    out.detail = "flight hours decreased";
  }
  if (out.reject != TrackReject::kNone) return out;
  last_arrived_id_ = test_id;
  last_arrived_h_ = flight_hours;
  waiting_.push_back(Entry{test_id, flight_hours, value});
  drain(out, false);
  return out;
}

TrackResult ActuatorTrack::on_anomaly(std::uint64_t test_id, bool detected) {
  TrackResult out;
  anomaly_seen_ = std::max(anomaly_seen_, test_id);
  if (detected && !started_ && !pending_detection_) {
    if (last_processed_id_ >= test_id) {
      start(test_id, out);  // its feature was released already (forced release, or statuses out of order)
    } else {
      pending_detection_ = test_id;
    }
  }
  drain(out, false);
  return out;
}

TrackResult ActuatorTrack::on_test_command(std::uint64_t test_id, std::span<const plant::ReportedSegment> segments) {
  TrackResult out;
  if (!exposure_mode() || test_id <= command_seen_) return out;
  if (test_id <= last_processed_id_) ++out.late_commands;
  // Missions skipped (a command lost, or a start after the first missions): their exposure is unknown.
  std::optional<std::uint32_t> first_new;
  for (const plant::ReportedSegment& s : segments) {
    if (clock_.applied_through_mission && s.mission <= *clock_.applied_through_mission) continue;
    first_new = first_new ? std::min(*first_new, s.mission) : s.mission;
  }
  if (first_new && *first_new > (clock_.applied_through_mission ? *clock_.applied_through_mission + 1 : 0))
    ++out.missing_commands;
  clock_.apply_missions(config_.exposure.params, config_.exposure.law, segments);
  command_seen_ = test_id;
  command_marks_.emplace_back(test_id, clock_.exposure_h);
  // Commands whose features never come (aborted tests, a feature service away): at most one mark per
  // waiting feature is needed, plus the base.
  while (command_marks_.size() > config_.max_waiting + 2) command_marks_.pop_front();
  drain(out, false);
  return out;
}

double ActuatorTrack::exposure_at(std::uint64_t test_id) const {
  // The exposure after the last command at or before the test (its own, or the check's first test).
  double e = command_marks_.empty() ? clock_.exposure_h : 0.0;
  bool found = false;
  for (const auto& [id, x] : command_marks_) {
    if (id > test_id) break;
    e = x;
    found = true;
  }
  if (!found && !command_marks_.empty()) e = command_marks_.front().second;  // older than every mark kept
  return e;
}

void ActuatorTrack::drain(TrackResult& out, bool force_all) {
  while (!waiting_.empty()) {
    const std::uint64_t id = waiting_.front().test_id;
    const bool command_known = !exposure_mode() || command_seen_ >= id;
    const bool due = ((started_ || id <= anomaly_seen_) && command_known) || force_all;
    const bool overflow = waiting_.size() > config_.max_waiting;
    if (!due && !overflow) break;
    if (!due) {
      if (!(started_ || id <= anomaly_seen_)) ++out.forced_releases;
      if (!command_known) ++out.missing_commands;
    }
    Entry e = waiting_.front();
    waiting_.pop_front();
    if (exposure_mode()) {
      e.exposure_h = exposure_at(e.test_id);
      // Keep the last mark at or before this test as the base of the next ones.
      while (command_marks_.size() > 1 && command_marks_[1].first <= e.test_id) command_marks_.pop_front();
    }
    process(e, out);
  }
}

void ActuatorTrack::make_prognoser() {
  if (exposure_mode()) {
    exposure_prognoser_.emplace(config_.prognoser, config_.exposure, config_.future);
  } else {
    prognoser_.emplace(config_.prognoser);
  }
}

RulEstimate ActuatorTrack::predict_now() const {
  return exposure_prognoser_ ? exposure_prognoser_->predict() : prognoser_->predict();
}

void ActuatorTrack::process(const Entry& e, TrackResult& out) {
  last_processed_id_ = e.test_id;
  if (started_) return observe(e, out, true);
  if (streaming_) {
    // The detection's own feature never came (the anomaly service released it with a later one): the
    // estimate at k is the state before this feature, as with the history (features <= k).
    if (pending_detection_ && e.test_id > *pending_detection_) {
      start(*pending_detection_, out);
      return observe(e, out, true);
    }
    if (!has_prognoser()) make_prognoser();
    observe(e, out, false);
    if (pending_detection_ && e.test_id == *pending_detection_) start(e.test_id, out);
    return;
  }
  history_.push_back(e);
  while (history_.size() > config_.history_size) history_.pop_front();
  if (pending_detection_ && e.test_id >= *pending_detection_) {
    const std::uint64_t k = *pending_detection_;
    pending_detection_.reset();
    start(k, out);  // observes and publishes the history after k, this feature included
  }
}

void ActuatorTrack::start(std::uint64_t detection_test_id, TrackResult& out) {
  started_ = true;
  pending_detection_.reset();
  detected_at_test_ = detection_test_id;
  out.started = true;
  if (streaming_) {
    // Everything up to k is observed already (k itself included when it came): one prediction.
    if (!has_prognoser()) make_prognoser();
    const RulEstimate e = predict_now();  // prediction_time_h: the last feature's hours (0 before any)
    out.outputs.push_back(TrackOutput{detection_test_id, e.prediction_time_h, e});
    drain(out, false);
    return;
  }
  make_prognoser();
  const std::vector<FeatureSample> before = history_up_to(detection_test_id);
  if (exposure_mode()) {
    // The history joins the window; the filter starts on the whole window at the detection.
    for (const Entry& e : history_) {
      if (e.test_id <= detection_test_id)
        (void)exposure_prognoser_->observe(e.flight_hours, e.exposure_h, e.value, false);
    }
    exposure_prognoser_->start_if_ready();
  } else {
    prognoser_->initialize(before, config_.history_threads);
  }
  out.outputs.push_back(
      TrackOutput{detection_test_id, before.empty() ? 0.0 : before.back().flight_hours, predict_now()});
  for (const Entry& e : history_) {
    if (e.test_id > detection_test_id) observe(e, out, true);
  }
  history_.clear();  // the Prognoser keeps its own window from here on
  drain(out, false);
}

void ActuatorTrack::observe(const Entry& e, TrackResult& out, bool publish) {
  const StepResult r = exposure_prognoser_ ? exposure_prognoser_->observe(e.flight_hours, e.exposure_h, e.value)
                                           : prognoser_->observe(e.flight_hours, e.value);
  if (!r.accepted) {
    out.reject = TrackReject::kFilterRefused;
    out.detail = std::string(to_string(r.reason));
    return;
  }
  if (publish) out.outputs.push_back(TrackOutput{e.test_id, e.flight_hours, predict_now()});
}

void ActuatorTrack::to_streaming_if_configured() {
  if (streaming_ || started_ || config_.history_size != 0) return;
  // A history-mode track before its start, restored under history_size 0: observing its history is
  // what its start would have done; from here on it streams.
  streaming_ = true;
  if (history_.empty()) return;
  make_prognoser();
  if (exposure_mode()) {
    for (const Entry& e : history_) (void)exposure_prognoser_->observe(e.flight_hours, e.exposure_h, e.value);
  } else {
    prognoser_->initialize(history_up_to(history_.back().test_id), config_.history_threads);
  }
  history_.clear();
}

std::vector<FeatureSample> ActuatorTrack::history_up_to(std::uint64_t test_id) const {
  std::vector<FeatureSample> out;
  for (const Entry& e : history_) {
    if (e.test_id <= test_id) out.push_back(FeatureSample{e.flight_hours, e.value});
  }
  return out;
}

namespace {
nlohmann::json entries_to_json(const auto& entries) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& e : entries) a.push_back({e.test_id, hex(e.flight_hours), hex(e.value), hex(e.exposure_h)});
  return a;
}
}  // namespace

std::string ActuatorTrack::serialize() const {
  nlohmann::json j{{"format", kFormat},
                   {"streaming", streaming_},
                   {"started", started_},
                   {"history", entries_to_json(history_)},
                   {"waiting", entries_to_json(waiting_)},
                   {"pending_detection", pending_detection_ ? nlohmann::json(*pending_detection_) : nlohmann::json()},
                   {"detected_at_test", detected_at_test_},
                   {"anomaly_seen", anomaly_seen_},
                   {"last_arrived_id", last_arrived_id_},
                   {"last_processed_id", last_processed_id_},
                   {"last_arrived_h", hex(last_arrived_h_)},
                   {"prognoser", prognoser_ ? prognoser_->to_json() : nlohmann::json()}};
  if (exposure_mode()) {
    nlohmann::json marks = nlohmann::json::array();
    for (const auto& [id, x] : command_marks_) marks.push_back({id, hex(x)});
    j["exposure"] = {{"winding_temp_c", hex(clock_.winding_temp_c)},
                     {"exposure_h", hex(clock_.exposure_h)},
                     {"operated_h", hex(clock_.operated_h)},
                     {"applied_through_mission", clock_.applied_through_mission
                                                     ? nlohmann::json(*clock_.applied_through_mission)
                                                     : nlohmann::json()},
                     {"command_seen", command_seen_},
                     {"marks", marks},
                     {"prognoser",
                      exposure_prognoser_ ? nlohmann::json(exposure_prognoser_->serialize()) : nlohmann::json()}};
  }
  return j.dump();
}

util::Result<ActuatorTrack> ActuatorTrack::deserialize(const TrackConfig& config, const std::string& text) {
  const auto fail = [](const std::string& why) { return util::Result<ActuatorTrack>::failure(why); };
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    ActuatorTrack t(config);
    if (!j.at("prognoser").is_null()) {
      const nlohmann::json& p = j.at("prognoser");  // an object since /2, the text of one before
      util::Result<Prognoser> r = p.is_string() ? Prognoser::deserialize(p.get<std::string>())
                                                : Prognoser::from_json(p);
      if (!r) return fail("prognoser: " + r.error);
      t.prognoser_ = std::move(r.value);
    }
    if (j.contains("pending_detection") && !j.at("pending_detection").is_null()) {
      t.pending_detection_ = j.at("pending_detection").get<std::uint64_t>();
    }
    t.detected_at_test_ = j.at("detected_at_test").get<std::uint64_t>();
    if (!j.contains("format")) {
      // The service's state before ActuatorTrack: history entries [t "%a", y "%a", test id].
      for (const auto& h : j.at("history")) {
        const Entry e{h.at(2).get<std::uint64_t>(), std::strtod(h.at(0).get<std::string>().c_str(), nullptr),
                      std::strtod(h.at(1).get<std::string>().c_str(), nullptr)};
        if (!t.prognoser_) t.history_.push_back(e);
        t.last_arrived_h_ = e.flight_hours;
      }
      t.last_arrived_id_ = t.last_processed_id_ = t.anomaly_seen_ = j.at("last_test_id").get<std::uint64_t>();
      if (t.prognoser_) t.last_arrived_h_ = std::max(t.last_arrived_h_, t.prognoser_->predict().prediction_time_h);
      t.started_ = t.prognoser_.has_value();
      t.streaming_ = false;
      t.to_streaming_if_configured();
      return t;
    }
    const std::string format = j.at("format").get<std::string>();
    if (format != kFormat && format != kFormatV1) return fail("unknown format " + j.at("format").dump());
    const bool v1 = format == kFormatV1;
    const auto read_entries = [](const nlohmann::json& a, std::deque<Entry>& into) {
      for (const auto& e : a) {
        into.push_back(
            Entry{e.at(0).get<std::uint64_t>(), unhex(e.at(1)), unhex(e.at(2)), e.size() > 3 ? unhex(e.at(3)) : 0.0});
      }
    };
    if (config.model == ModelKind::kExposure) {
      if (!j.contains("exposure")) return fail("the exposure model's state is missing (a track of the paper's model?)");
      const nlohmann::json& x = j.at("exposure");
      t.clock_.winding_temp_c = unhex(x.at("winding_temp_c"));
      t.clock_.exposure_h = unhex(x.at("exposure_h"));
      t.clock_.operated_h = unhex(x.at("operated_h"));
      if (!x.at("applied_through_mission").is_null())
        t.clock_.applied_through_mission = x.at("applied_through_mission").get<std::uint32_t>();
      t.command_seen_ = x.at("command_seen").get<std::uint64_t>();
      for (const auto& m : x.at("marks")) t.command_marks_.emplace_back(m.at(0).get<std::uint64_t>(), unhex(m.at(1)));
      if (!std::isfinite(t.clock_.winding_temp_c) || !std::isfinite(t.clock_.exposure_h) || t.clock_.exposure_h < 0.0)
        return fail("exposure state not finite");
      if (!x.at("prognoser").is_null()) {
        util::Result<ExposurePrognoser> r = ExposurePrognoser::deserialize(config.prognoser, config.exposure,
                                                                           config.future,
                                                                           x.at("prognoser").get<std::string>());
        if (!r) return fail(r.error);
        t.exposure_prognoser_ = std::move(r.value);
      }
      if (t.prognoser_) return fail("the paper model's prognoser in an exposure-model track");
    } else if (j.contains("exposure")) {
      return fail("an exposure-model track read with the paper's model");
    }
    read_entries(j.at("history"), t.history_);
    read_entries(j.at("waiting"), t.waiting_);
    t.anomaly_seen_ = j.at("anomaly_seen").get<std::uint64_t>();
    t.last_arrived_id_ = j.at("last_arrived_id").get<std::uint64_t>();
    t.last_processed_id_ = j.at("last_processed_id").get<std::uint64_t>();
    t.last_arrived_h_ = unhex(j.at("last_arrived_h"));
    // /1 had no modes: the history mode, started when the prognoser exists.
    t.streaming_ = v1 ? false : j.at("streaming").get<bool>();
    t.started_ = v1 ? t.prognoser_.has_value() : j.at("started").get<bool>();
    if (t.started_ && !t.has_prognoser()) return fail("started without a prognoser");
    if (!t.streaming_ && t.has_prognoser() && !t.started_) return fail("history mode: a prognoser before the start");
    if (t.streaming_ && !t.history_.empty()) return fail("streaming mode: a history");
    if (t.started_ && t.pending_detection_) return fail("started with a pending detection");
    if (t.has_prognoser() && !t.history_.empty()) return fail("history kept after the start");
    if (!t.streaming_ && config.history_size > 0 && t.history_.size() > config.history_size) {
      return fail("history longer than history_size");
    }
    std::uint64_t prev = 0;
    for (const Entry& e : t.history_) {
      if (e.test_id <= prev) return fail("history test ids not increasing");
      prev = e.test_id;
    }
    if (!t.history_.empty() && t.history_.back().test_id != t.last_processed_id_)
      return fail("history/processed mismatch");
    for (const Entry& e : t.waiting_) {
      if (e.test_id <= prev || !std::isfinite(e.value) || !std::isfinite(e.flight_hours))
        return fail("bad waiting entry");
      prev = e.test_id;
    }
    if (prev > t.last_arrived_id_) return fail("waiting beyond the last arrival");
    t.to_streaming_if_configured();
    return t;
  } catch (const std::exception& e) {
    return fail(std::string("malformed track state: ") + e.what());
  }
}

}  // namespace phm::prognostics
