// sequencer_node.cpp: see sequencer_node.hpp.
#include "sequencer_node.hpp"

#include "phm/common/idl_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace phm::sequencer {

namespace {
constexpr const char* kNs = "sequencer";
constexpr auto kRejoinSettle = std::chrono::milliseconds(300);
std::string state_key(const ScheduleConfig& c) { return "schedule/" + c.surface_id; }
}  // namespace

void SequencerConfig::declare(service::Parameters& p) {
  p.add("surface", schedule.surface_id, "surface id (also the default instance name)");
  p.add("actuators", actuators_, "the surface's two actuator ids")
      .values(2)
      .check(
          [](const std::vector<std::string>& a) -> std::optional<std::string> {
            if (a.size() != 2 || a[0] == a[1]) return "must be two different ids";
            return std::nullopt;
          },
          "two different ids");
  p.add("seed", schedule.seed, "seed of the missions and of every test's variations");
  p.add("rate", rate_, "'max', or flight hours per wall second")
      .check(
          [](const std::string& r) -> std::optional<std::string> {
            if (r == "max") return std::nullopt;
            char* end = nullptr;
            const double v = std::strtod(r.c_str(), &end);
            if (r.empty() || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
              return "must be 'max' or a positive number, not '" + r + "'";
            return std::nullopt;
          },
          "`max` or > 0");
  p.add("hours", max_hours, "stop after this many flight hours (0: at end of life)").range(0.0, 1e9);
  p.add("eol_fault_ratio", eol_fault_ratio, "fault ratio that ends the run (§6.1)").range(0.0, 1.0);
  p.add("test_timeout_s", test_timeout_s, "seconds before an unreported test is aborted")
      .range(1e-3, 1e6)
      .flag("--test-timeout");
  p.add("sim_wait_s", sim_wait_s, "seconds to wait for the simulators at start").range(1e-3, 1e6).flag("--sim-wait");
  p.add("state_dir", state_dir, "directory of the embedded state store (\"\": no persistence)");
}

void SequencerConfig::finish(const service::Parameters&, service::CommonOptions& common) {
  schedule.actuator_a = actuators_.at(0);
  schedule.actuator_b = actuators_.at(1);
  rate_h_per_s = rate_ == "max" ? 0.0 : std::strtod(rate_.c_str(), nullptr);
  if (common.instance.empty()) common.instance = schedule.surface_id;
}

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
  // The simulators on the bus now: ACTIVE heartbeats in, any other state or a lost writer (a killed
  // process, after its lease) out. Invalid samples carry the key of the instance that changed.
  for (;;) {
    auto batch = status_.reader().take(32);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const phm_ServiceStatus& s = batch.sample(i);
      if (idl::get_string(s.service) != "phm-ema-sim") continue;
      const std::string instance = idl::get_string(s.instance);
      const bool alive = batch.valid(i) && s.state == phm_ACTIVE && batch.info(i).instance_state == DDS_IST_ALIVE;
      if (alive) {
        if (sims_active_.insert(instance).second) rejoined_at_ = std::chrono::steady_clock::now();
      } else if (sims_active_.erase(instance) > 0) {
        spdlog::warn("simulator '{}' left the bus", instance);
      }
    }
    if (batch.size() < 32) break;
  }
}

void SequencerNode::on_truth() {
  truth_.reader().take_each([this](const phm_SimTruth& t, const dds_sample_info_t&) {
    rt_.count_received();
    const std::string actuator = idl::get_string(t.actuator_id);
    reported_[t.test_id].insert(actuator);
    if (t.aborted) {
      aborted_[t.test_id] = true;
      spdlog::warn("test {} aborted by '{}': {}", t.test_id, actuator, idl::get_string(t.abort_reason));
      // The partner that has not reported is taken as gone until it is heard again (its next
      // heartbeat if it is alive, its first one if it is restarted): the next test waits for it.
      if (schedule_.outstanding() == std::optional<uint64_t>(t.test_id)) {
        for (const std::string& other : {testing_a_, testing_b_}) {
          if (other != actuator && !reported_[t.test_id].count(other) && sims_active_.erase(other) > 0) {
            spdlog::warn("simulator '{}' silent in test {}: waiting for it before the next test", other, t.test_id);
          }
        }
      }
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
  testing_a_ = t.monitored;
  testing_b_ = t.opposing;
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
  const bool both_on_bus = sims_active_.count(sc.actuator_a) && sims_active_.count(sc.actuator_b);
  // Wait until both simulators are on the bus before the first command.
  if (schedule_.tests_commanded() == 0 && !schedule_.outstanding() && !both_on_bus) {
    if (now - started_ > std::chrono::duration<double>(config_.sim_wait_s)) {
      spdlog::error("simulators '{}' and '{}' not on the bus after {} s", sc.actuator_a, sc.actuator_b,
                    config_.sim_wait_s);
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
    // Reports of this and of older tests (a late one after a time-out) are of no use any more.
    reported_.erase(reported_.begin(), reported_.upper_bound(*id));
    aborted_.erase(aborted_.begin(), aborted_.upper_bound(*id));
    persist();
    if (max_fault_ratio_ >= config_.eol_fault_ratio) {
      finish("end of life reached (fault ratio " + std::to_string(max_fault_ratio_) + ")");
      return;
    }
  }
  if (now < resume_at_) return;
  const std::optional<double> h = schedule_.advance(config_.max_hours);
  if (!h) {
    finish("flight-hour limit reached");
    return;
  }
  if (config_.rate_h_per_s > 0.0 && *h > 0.0) {
    resume_at_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(*h / config_.rate_h_per_s));
    return;
  }
  // A simulator that left the bus (killed, restarting) is waited for up to --sim-wait before the
  // next test; after that the test is commanded anyway and ends aborted or timed out, so a missing
  // simulator costs checks, never a hang.
  if (!both_on_bus) {
    if (!sim_missing_since_) {
      sim_missing_since_ = now;
      spdlog::warn("waiting up to {} s for both simulators before test {}", config_.sim_wait_s,
                   schedule_.tests_commanded() + sc.first_test_id);
    }
    if (now - *sim_missing_since_ < std::chrono::duration<double>(config_.sim_wait_s)) return;
  } else {
    sim_missing_since_.reset();
    // A simulator that has just (re)joined has announced its heartbeat; give the discovery of its
    // command reader a moment, or it may miss the (volatile) command.
    if (schedule_.tests_commanded() > 0 && now - rejoined_at_ < kRejoinSettle) return;
  }
  if (auto t = schedule_.next_test()) command(*t);
}

}  // namespace phm::sequencer
