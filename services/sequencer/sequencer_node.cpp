// sequencer_node.cpp: see sequencer_node.hpp.
#include "sequencer_node.hpp"

#include "phm/common/idl_util.hpp"

#include <algorithm>

namespace phm::sequencer {

namespace {
constexpr const char* kNs = "sequencer";
std::string state_key(const ScheduleConfig& c) { return "schedule/" + c.surface_id; }
}  // namespace

SequencerNode::SequencerNode(service::ServiceRuntime& runtime, SequencerConfig config)
    : rt_(runtime),
      config_(std::move(config)),
      schedule_(config_.schedule),
      commands_(runtime.participant()),
      truth_(runtime.participant()),
      status_(runtime.participant(), dds::qos::status_reader()),
      started_(std::chrono::steady_clock::now()) {
  if (!config_.state_dir.empty()) {
    store_ = std::make_unique<state::StateStore>(std::filesystem::path(config_.state_dir) / "sequencer.db");
    if (auto saved = store_->get(kNs, state_key(config_.schedule))) {
      schedule_ = CheckSchedule::deserialize(*saved, config_.schedule);
      spdlog::info("resumed surface '{}' at {:.1f} flight hours, {} tests commanded", config_.schedule.surface_id,
                   schedule_.flight_hours(), schedule_.tests_commanded());
    }
  }
  rt_.on_trigger(truth_.condition(), [this] { on_truth(); });
  rt_.on_trigger(status_.condition(), [this] { on_status(); });
  rt_.every(std::chrono::milliseconds(20), [this] { pump(); });
}

void SequencerNode::on_status() {
  status_.reader().take_each([this](const phm_ServiceStatus& s, const dds_sample_info_t&) {
    if (idl::get_string(s.service) == "phm-ema-sim" && s.state == phm_ACTIVE) sims_active_.insert(idl::get_string(s.instance));
  });
}

void SequencerNode::on_truth() {
  truth_.reader().take_each([this](const phm_SimTruth& t, const dds_sample_info_t&) {
    rt_.count_received();
    const std::string actuator = idl::get_string(t.actuator_id);
    reported_[t.test_id].insert(actuator);
    if (t.aborted) {
      aborted_[t.test_id] = true;
      spdlog::warn("test {} aborted by '{}': {}", t.test_id, actuator, idl::get_string(t.abort_reason));
    } else {
      max_fault_ratio_ = std::max({max_fault_ratio_, t.fault_ratio_a, t.fault_ratio_b, t.fault_ratio_c});
    }
  });
  pump();
}

void SequencerNode::command(const PlannedTest& t) {
  phm_TestCommand c{};
  idl::set_string(c.surface_id, config_.schedule.surface_id);
  c.test_id = t.test_id;
  c.kind = t.kind == CheckKind::kPreFlight ? phm_PRE_FLIGHT : phm_POST_FLIGHT;
  idl::set_string(c.monitored_actuator, t.monitored);
  idl::set_string(c.opposing_actuator, t.opposing);
  c.flight_hours = t.flight_hours;
  c.ambient_temp_c = t.ambient_c;
  c.seed = t.seed;
  c.mission = t.mission;
  std::vector<phm_MissionSegment> segs;
  for (const Segment& s : t.segments) {
    segs.push_back(phm_MissionSegment{static_cast<phm_FlightPhase>(s.phase), s.duration_h, s.ambient_start_c,
                                      s.ambient_end_c, s.load_fraction, s.mission});
  }
  c.segments._length = c.segments._maximum = static_cast<uint32_t>(segs.size());
  c.segments._buffer = segs.empty() ? nullptr : segs.data();
  c.segments._release = false;
  commands_.write(c);
  rt_.count_published();
  test_started_ = std::chrono::steady_clock::now();
  spdlog::debug("test {} commanded: {} monitored, {} opposing, {:.2f} h", t.test_id, t.monitored, t.opposing,
                t.flight_hours);
}

void SequencerNode::persist() {
  if (store_) store_->put(kNs, state_key(config_.schedule), schedule_.serialize());
}

void SequencerNode::finish(const std::string& why) {
  if (finishing_) return;
  finishing_ = true;
  persist();
  spdlog::info("run complete at {:.1f} flight hours: {} ({} tests, {} aborted)", schedule_.flight_hours(), why,
               schedule_.tests_commanded(), schedule_.tests_aborted());
  rt_.request_stop(service::kExitOk);
}

void SequencerNode::pump() {
  if (finishing_) return;
  const auto now = std::chrono::steady_clock::now();
  const ScheduleConfig& sc = config_.schedule;
  // Wait until both simulators are on the bus before the first command.
  if (schedule_.tests_commanded() == 0 && !schedule_.outstanding() &&
      !(sims_active_.count(sc.actuator_a) && sims_active_.count(sc.actuator_b))) {
    if (now - started_ > std::chrono::duration<double>(config_.sim_wait_s)) {
      spdlog::error("simulators '{}' and '{}' not on the bus after {} s", sc.actuator_a, sc.actuator_b, config_.sim_wait_s);
      rt_.request_stop(service::kExitFailure);
    }
    return;
  }
  if (auto id = schedule_.outstanding()) {
    const bool both = reported_[*id].size() >= 2;
    const bool aborted = aborted_.count(*id) > 0;
    const bool timed_out = now - test_started_ > std::chrono::duration<double>(config_.test_timeout_s);
    if (!(both || aborted || timed_out)) return;
    if (timed_out && !both && !aborted) spdlog::warn("test {} timed out after {} s", *id, config_.test_timeout_s);
    schedule_.complete(*id, aborted || !both);
    reported_.erase(*id);
    aborted_.erase(*id);
    persist();
    if (max_fault_ratio_ >= config_.eol_fault_ratio) {
      finish("end of life reached (fault ratio " + std::to_string(max_fault_ratio_) + ")");
      return;
    }
  }
  if (now < resume_at_) return;
  if (schedule_.between_checks()) {
    // The hour limit ends the run after a post-flight check, so every mission flown is checked.
    if (config_.max_hours > 0.0 && schedule_.current_check() == CheckKind::kPostFlight &&
        schedule_.flight_hours() >= config_.max_hours) {
      finish("flight-hour limit reached");
      return;
    }
    const double h = schedule_.fly();
    if (config_.rate_h_per_s > 0.0 && h > 0.0) {
      resume_at_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(h / config_.rate_h_per_s));
      return;
    }
  }
  if (auto t = schedule_.next_test()) command(*t);
}

}  // namespace phm::sequencer
