// ema_sim_node.cpp: see ema_sim_node.hpp.
#include "ema_sim_node.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/common/tsan.hpp"
#include "phm/plant_sim/test_plan.hpp"

#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>

namespace phm::ema_sim {

namespace {
constexpr const char* kNs = "ema_sim";
using Clock = std::chrono::steady_clock;
constexpr auto kResendAfter = std::chrono::milliseconds(100);
constexpr const char* kNonFinitePartner = "non_finite_partner_force";
dds::Qos force_reader_qos() {
  dds::Qos q = dds::qos::lockstep();  // reliable, volatile, KEEP_ALL
  q.ignore_local_participant();
  return q;
}
// The writer never blocks: the listener writes on Cyclone's receive thread, which is also the thread
// that processes the acknowledgements a throttled writer waits for. When the writer's cache of
// unacknowledged samples is full, dds_write() returns DDS_RETCODE_TIMEOUT at once and the loop
// thread retries the write until the acknowledgements have come (Lockstep::write_pending).
dds::Qos force_writer_qos() {
  dds::Qos q = force_reader_qos();
  q.reliable(std::chrono::milliseconds(0));
  return q;
}
template <std::size_t N>
bool same(const char (&a)[N], const std::string& b) {
  return strnlen(a, N) == b.size() && std::memcmp(a, b.data(), b.size()) == 0;
}
}  // namespace

// The test in progress, shared by the loop thread and the force reader's listener.
struct EmaSimNode::Lockstep {
  std::mutex mutex;
  std::condition_variable changed;
  bool active = false;
  uint64_t test_id = 0;
  std::string partner;
  plant::CoSimActuator* sim = nullptr;
  uint64_t steps = 0;
  uint64_t next = 0;  // the next step to advance; the test is done at next == steps
  double h = 0.0;
  std::map<uint64_t, plant::Exchange> inbox;  // the partner's steps not used yet (at most one ahead)
  // Samples of later tests of this surface that came before their command (the partner started
  // first): test id → actuator → steps. Bounded to a few tests; older ones are dropped.
  std::map<uint64_t, std::map<std::string, std::vector<plant::Exchange>>> early;
  uint64_t newest_started = 0;
  std::string error;            // set: the test is aborted with this reason
  bool rejected_input = false;  // the abort is a rejected partner sample (counted)
  bool write_pending = false;   // `out` is not written yet: the writer was throttled
  uint64_t throttled = 0;
  Clock::time_point progress_at;
  Clock::duration t_plant{}, t_write{};
  uint64_t takes = 0, wakeups = 0, resent = 0;
  phm_ForceSample out{};       // the last step written (or to write, when write_pending)
  phm_ForceSample prev_out{};  // the one before it
  bool has_prev = false;
};

plant::InverterLevel parse_inverter(const std::string& s) {
  if (s == "averaged") return plant::InverterLevel::kAveraged;
  if (s == "switching") return plant::InverterLevel::kSwitching;
  throw service::ConfigError("inverter must be 'averaged' or 'switching', not '" + s + "'");
}
plant::FaultModel parse_fault_model(const std::string& s) {
  if (s == "inter-turn") return plant::FaultModel::kInterTurn;
  if (s == "eq5") return plant::FaultModel::kPaperEq5;
  throw service::ConfigError("fault_model must be 'inter-turn' or 'eq5', not '" + s + "'");
}
plant::PlantParams load_plant_params(const std::string& path) {
  if (path.empty()) return plant::default_params();
  util::Result<plant::PlantParams> p = plant::load_params(path);
  if (!p) throw service::ConfigError(p.error);
  return *std::move(p);
}

void EmaSimConfig::declare(service::Parameters& p) {
  p.add("actuator", actuator_id, "actuator id (also the default instance name); required");
  p.add("surface", surface_id, "surface the actuator moves; required");
  p.add("scenario", scenario_file_, "degradation scenario file (\"\": a healthy actuator)");
  p.add("params", params_file_, "plant parameter file (\"\": the built-in aileron EMA)");
  p.add("inverter", inverter_, "inverter model").choices({"averaged", "switching"});
  p.add("fault_model", fault_model_, "inter-turn fault model: the inter-turn loop, or the paper's Eq. 5")
      .choices({"inter-turn", "eq5"});
  p.add("plant", plant_,
        "plant path: reference (SUNDIALS, Box-Muller noise), fast (exponential RK, ziggurat) or "
        "fast-reference-noise (exponential RK, Box-Muller)")
      .choices({"reference", "fast", "fast-reference-noise"});
  p.add("partner_timeout_s", partner_timeout_s, "seconds without the partner before a test aborts")
      .range(1e-3, 1e6)
      .flag("--partner-timeout");
  p.add("state_dir", state_dir, "directory of the embedded state store (\"\": no persistence)");
}

void EmaSimConfig::finish(const service::Parameters&, service::CommonOptions& common) {
  if (actuator_id.empty() || surface_id.empty())
    throw service::ConfigError("actuator and surface are required (--actuator, --surface)");
  if (common.instance.empty()) common.instance = actuator_id;
  scenario.id = actuator_id;
  if (!scenario_file_.empty()) {
    const util::Result<Scenario> s = load_scenario(scenario_file_);
    if (!s) throw service::ConfigError(s.error);
    const ActuatorScenario* mine = s->find(actuator_id);
    if (mine == nullptr) throw service::ConfigError(scenario_file_ + ": no [actuator " + actuator_id + "] section");
    if (s->surface != surface_id)
      throw service::ConfigError(scenario_file_ + ": surface is '" + s->surface + "', not '" + surface_id + "'");
    scenario = *mine;
  }
  params = load_plant_params(params_file_);
  plant.inverter = parse_inverter(inverter_);
  plant.fault_model = parse_fault_model(fault_model_);
  plant.plant_path = plant::parse_plant_path(plant_);
}

EmaSimNode::EmaSimNode(service::ServiceRuntime& runtime, EmaSimConfig config)
    : rt_(runtime),
      config_(std::move(config)),
      health_(ActuatorHealth::initial(config_.scenario)),
      lockstep_(std::make_unique<Lockstep>()),
      commands_(runtime.participant()),
      force_in_(runtime.participant(), force_reader_qos()),
      force_out_(runtime.participant(), force_writer_qos()),
      windows_(runtime.participant()),
      truth_(runtime.participant()) {
  if (!config_.state_dir.empty()) {
    store_ = std::make_unique<state::StateStore>(std::filesystem::path(config_.state_dir) /
                                                 ("ema_sim_" + config_.actuator_id + ".db"));
    std::optional<std::string> saved = store_->get(kNs, config_.actuator_id);
    if (saved) {
      try {
        const nlohmann::json j = nlohmann::json::parse(*saved);
        util::Result<ActuatorHealth> h = ActuatorHealth::deserialize(j.at("health").get<std::string>());
        if (!h) throw std::runtime_error(h.error);
        health_ = *std::move(h);
        last_test_id_ = j.at("last_test_id").get<uint64_t>();
      } catch (const std::exception& e) {  // JSON errors and bad numbers
        health_ = ActuatorHealth::initial(config_.scenario);
        last_test_id_ = 0;
        service::quarantine_state_row(rt_, *store_, kNs, config_.actuator_id, e.what());
        saved.reset();
      }
    }
    if (saved) {
      spdlog::info("restored '{}' after {:.1f} operated hours (W_f = {:.4g}, {:.4g}, {:.4g})", config_.actuator_id,
                   health_.operated_h, health_.health.fault_ratio[0], health_.health.fault_ratio[1],
                   health_.health.fault_ratio[2]);
    }
  }
  lockstep_->newest_started = last_test_id_;  // restored above, before the listener exists
  idl::set_string(lockstep_->out.actuator_id, config_.actuator_id);
  idl::set_string(lockstep_->out.surface_id, config_.surface_id);
  force_listener_ = dds_create_listener(this);
  dds_lset_data_available(force_listener_, &EmaSimNode::on_force_available);
  tsan::release(this);  // everything above is the listener's (Cyclone orders it; TSan cannot see how)
  dds::check(dds_set_listener(force_in_.reader().handle(), force_listener_), "dds_set_listener");
  rt_.on_trigger(commands_.condition(), [this] {
    // Copy the commands out of the loan first: a test takes a while and must not hold the loan.
    std::vector<phm_TestCommand> pending;
    std::vector<std::vector<phm_MissionSegment>> segments;
    commands_.reader().take_each([&](const phm_TestCommand& c, const dds_sample_info_t&) {
      pending.push_back(c);
      segments.emplace_back(c.segments._buffer, c.segments._buffer + (c.segments._buffer ? c.segments._length : 0));
    });
    for (std::size_t i = 0; i < pending.size() && !rt_.stopping(); ++i) {
      pending[i].segments._buffer = segments[i].empty() ? nullptr : segments[i].data();
      on_command(pending[i]);
    }
  });
}

EmaSimNode::~EmaSimNode() {
  (void)dds_set_listener(force_in_.reader().handle(), nullptr);  // waits for a call in progress
  tsan::acquire(this);
  dds_delete_listener(force_listener_);
}

void EmaSimNode::on_force_available(dds_entity_t, void* self) noexcept {
  // On Cyclone's receive thread: nothing may leave it (an exception would end in std::terminate).
  // pump_lockstep turns the plant's failures into the test's abort; what is left (an allocation
  // failure) aborts the test the same way.
  tsan::acquire(self);
  auto* node = static_cast<EmaSimNode*>(self);
  {
    std::lock_guard<std::mutex> lock(node->lockstep_->mutex);
    Lockstep& ls = *node->lockstep_;
    ++ls.wakeups;
    try {
      node->pump_lockstep();
    } catch (const std::exception& e) {
      if (ls.error.empty()) ls.error = std::string("lockstep failure: ") + e.what();
      ls.changed.notify_all();
    } catch (...) {
      if (ls.error.empty()) ls.error = "lockstep failure: unknown exception";
      ls.changed.notify_all();
    }
  }
  tsan::release(self);  // to the destructor, after dds_set_listener(nullptr)
}

void EmaSimNode::pump_lockstep() {
  Lockstep& ls = *lockstep_;
  // Take what is there into the inbox (no allocation per sample: the loan goes back at once).
  constexpr std::size_t kBatch = 16;
  void* ptrs[kBatch];
  dds_sample_info_t infos[kBatch];
  for (;;) {
    std::fill(std::begin(ptrs), std::end(ptrs), nullptr);
    const dds_return_t n = dds_take(force_in_.reader().handle(), ptrs, infos, kBatch, kBatch);
    if (n <= 0) break;
    ++ls.takes;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto& f = *static_cast<const phm_ForceSample*>(ptrs[i]);
      if (!same(f.surface_id, config_.surface_id)) continue;
      const plant::Exchange x{f.step, f.force_n, f.rod_position_m, f.rod_velocity_m_s};
      if (ls.active && f.test_id == ls.test_id) {
        if (same(f.actuator_id, ls.partner) && f.step >= ls.next) ls.inbox[f.step] = x;
      } else if (f.test_id > ls.newest_started) {
        // The partner already runs a test whose command has not reached this process yet.
        ls.early[f.test_id][idl::get_string(f.actuator_id)].push_back(x);
        while (ls.early.size() > 4) ls.early.erase(ls.early.begin());
      }
    }
    (void)dds_return_loan(force_in_.reader().handle(), ptrs, n);
    if (static_cast<std::size_t>(n) < kBatch) break;
  }
  if (!ls.active || !ls.error.empty() || ls.write_pending) return;
  // Advance as far as the partner's steps allow; after step k, publish step k+1.
  bool moved = false;
  for (auto it = ls.inbox.find(ls.next); it != ls.inbox.end() && ls.next < ls.steps; it = ls.inbox.find(ls.next)) {
    const plant::Exchange& partner = it->second;
    if (!(std::isfinite(partner.force_sensor_n) && std::isfinite(partner.rod_position_m) &&
          std::isfinite(partner.rod_velocity_mps))) {
      ls.error = std::string(kNonFinitePartner) + ": partner '" + ls.partner +
                 "' sent a non-finite force, rod position or "
                 "rod velocity at step " +
                 std::to_string(ls.next);
      ls.rejected_input = true;
      break;
    }
    const auto t0 = Clock::now();
    plant::Exchange mine;
    try {
      // The plant's solver can fail (an expected outcome, counted by phm-eval): the test is aborted.
      ls.sim->advance(ls.next, partner);
      if (ls.next + 1 < ls.steps) mine = ls.sim->local_output(ls.next + 1);
    } catch (const std::exception& e) {
      ls.error = "plant failure at step " + std::to_string(ls.next) + ": " + e.what();
      break;
    }
    if (!(std::isfinite(mine.force_sensor_n) && std::isfinite(mine.rod_position_m) &&
          std::isfinite(mine.rod_velocity_mps))) {
      ls.error = "plant failure at step " + std::to_string(ls.next) + ": non-finite force or rod state";
      break;
    }
    ls.inbox.erase(it);
    ++ls.next;
    moved = true;
    if (ls.next == ls.steps) {
      ls.t_plant += Clock::now() - t0;
      break;
    }
    const auto t1 = Clock::now();
    ls.prev_out = ls.out;
    ls.has_prev = true;
    ls.out.test_id = ls.test_id;
    ls.out.step = ls.next;
    ls.out.time_s = static_cast<double>(ls.next) * ls.h;
    ls.out.force_n = mine.force_sensor_n;
    ls.out.rod_position_m = mine.rod_position_m;
    ls.out.rod_velocity_m_s = mine.rod_velocity_mps;
    const dds_return_t rc = dds_write(force_out_.writer().handle(), &ls.out);
    ls.t_plant += t1 - t0;
    ls.t_write += Clock::now() - t1;
    if (rc == DDS_RETCODE_TIMEOUT) {  // throttled: the loop thread writes it (see force_writer_qos)
      ls.write_pending = true;
      ++ls.throttled;
      break;
    }
    if (rc != DDS_RETCODE_OK) {
      ls.error = std::string("force write failed at step ") + std::to_string(ls.next) + ": " + dds_strretcode(rc);
      break;
    }
  }
  if (moved || !ls.error.empty()) {
    ls.progress_at = Clock::now();
    ls.changed.notify_all();
  }
}

void EmaSimNode::persist() {
  if (!store_) return;
  nlohmann::json j{{"health", health_.serialize()}, {"last_test_id", last_test_id_}};
  store_->put(kNs, config_.actuator_id, j.dump());
}

void EmaSimNode::on_command(const phm_TestCommand& c) {
  if (idl::get_string(c.surface_id) != config_.surface_id) return;
  const std::string monitored = idl::get_string(c.monitored_actuator);
  const std::string opposing = idl::get_string(c.opposing_actuator);
  const std::string& me = config_.actuator_id;
  if (monitored != me && opposing != me) return;
  rt_.count_received();
  if (monitored == opposing) {
    rt_.count_rejected("bad_command: monitored and opposing actuator are the same");
    return;
  }
  if (c.test_id <= last_test_id_) {
    rt_.count_rejected("out_of_order_test_id: test " + std::to_string(c.test_id) + " after " +
                       std::to_string(last_test_id_));
    return;
  }
  last_test_id_ = c.test_id;
  // Age the windings by the segments flown since the previous check (Eq. 4, Eq. 7).
  std::vector<SegmentInput> reported;
  for (uint32_t i = 0; c.segments._buffer != nullptr && i < c.segments._length; ++i) {
    const phm_MissionSegment& m = c.segments._buffer[i];
    reported.push_back(SegmentInput{m.duration_h, m.ambient_start_c, m.ambient_end_c, m.load_fraction, m.mission});
  }
  const ScreenedSegments segs = screen_segments(reported);
  for (const std::string& why : segs.refused) rt_.count_rejected(why);
  apply_missions(health_, config_.scenario, config_.law, config_.params, segs.flown);
  persist();

  const bool is_monitored = monitored == me;
  plant::AcquisitionWindow window;
  plant::ActuatorTruth truth;
  const std::string reason = run_test(c,
                                      is_monitored ? plant::ActuatorRole::kMonitored : plant::ActuatorRole::kOpposing,
                                      is_monitored ? opposing : monitored, window, truth);
  if (!reason.empty()) {
    if (lockstep_->rejected_input) rt_.count_rejected(reason);  // set while the test ran; it is over
    spdlog::warn("test {} aborted: {}", c.test_id, reason);
    publish_truth(c, nullptr, reason);
    return;
  }
  phm_PhaseCurrentWindow w{};
  idl::set_string(w.actuator_id, me);
  idl::set_string(w.surface_id, config_.surface_id);
  w.test_id = c.test_id;
  w.flight_hours = c.flight_hours;
  w.sample_rate_hz = window.sample_rate_hz;
  w.role = is_monitored ? phm_ROLE_MONITORED : phm_ROLE_OPPOSING;
  idl::borrow_sequence(w.i_a, window.i_a);
  idl::borrow_sequence(w.i_b, window.i_b);
  idl::borrow_sequence(w.i_c, window.i_c);
  idl::borrow_sequence(w.v_a, window.v_a);
  idl::borrow_sequence(w.v_b, window.v_b);
  idl::borrow_sequence(w.v_c, window.v_c);
  idl::borrow_sequence(w.ihat_a, window.ihat_a);
  idl::borrow_sequence(w.ihat_b, window.ihat_b);
  idl::borrow_sequence(w.ihat_c, window.ihat_c);
  windows_.write(w);
  rt_.count_published();
  publish_truth(c, &window, "");
}

std::string EmaSimNode::run_test(const phm_TestCommand& c, plant::ActuatorRole role, const std::string& partner,
                                 plant::AcquisitionWindow& window, plant::ActuatorTruth& truth) {
  const plant::TestOptions opt = test_options(config_.plant, c.seed, c.ambient_temp_c);  // the pair's settings
  // Both processes draw the same plan from the command's seed; each takes its own actuator's spec.
  const bool monitored = role == plant::ActuatorRole::kMonitored;
  const plant::HealthState healthy{};
  const plant::PairTestPlan plan = plant::make_pair_test_plan(config_.params, monitored ? health_.health : healthy,
                                                              monitored ? healthy : health_.health, opt);
  plant::CoSimActuator sim;
  sim.begin_test(role, plan.spec[monitored ? 0 : 1]);
  const auto timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.partner_timeout_s));
  Lockstep& ls = *lockstep_;
  std::unique_lock<std::mutex> lock(ls.mutex);
  const auto t_begin = Clock::now();
  ls.active = true;
  ls.test_id = c.test_id;
  ls.newest_started = std::max(ls.newest_started, c.test_id);
  ls.partner = partner;
  ls.sim = &sim;
  ls.steps = sim.steps_per_test();
  ls.next = 0;
  ls.h = plant::macro_step_s(config_.params);
  ls.inbox.clear();
  ls.error.clear();
  ls.rejected_input = false;
  ls.t_plant = ls.t_write = Clock::duration{};
  ls.takes = ls.wakeups = 0;
  // What the partner sent before this process had the command.
  if (auto e = ls.early.find(c.test_id); e != ls.early.end()) {
    if (auto p = e->second.find(partner); p != e->second.end()) {
      for (const plant::Exchange& x : p->second) ls.inbox[x.step] = x;
    }
  }
  ls.early.erase(ls.early.begin(), ls.early.upper_bound(c.test_id));
  // Step 0 from this thread; the listener takes it from there.
  const plant::Exchange first = sim.local_output(0);
  ls.out.test_id = c.test_id;
  ls.out.step = 0;
  ls.out.time_s = 0.0;
  ls.out.force_n = first.force_sensor_n;
  ls.out.rod_position_m = first.rod_position_m;
  ls.out.rod_velocity_m_s = first.rod_velocity_mps;
  ls.write_pending = true;
  ls.has_prev = false;
  ls.throttled = ls.resent = 0;
  ls.progress_at = Clock::now();
  pump_lockstep();
  std::string reason;
  while (reason.empty() && ls.next < ls.steps) {
    if (ls.write_pending && ls.error.empty()) {
      const dds_return_t rc = dds_write(force_out_.writer().handle(), &ls.out);
      if (rc == DDS_RETCODE_OK) {
        ls.write_pending = false;
        ls.progress_at = Clock::now();
        pump_lockstep();  // the partner's steps that came meanwhile
        continue;
      }
      if (rc != DDS_RETCODE_TIMEOUT) {
        ls.error = "force write failed at step " + std::to_string(ls.out.step) + ": " + dds_strretcode(rc);
      } else if (Clock::now() - ls.progress_at > timeout) {
        reason = "force write to partner '" + partner + "' throttled for " + std::to_string(config_.partner_timeout_s) +
                 " s at step " + std::to_string(ls.out.step) + " (no acknowledgements)";
      } else {
        ls.changed.wait_for(lock, std::chrono::microseconds(200));  // let the acknowledgements in
      }
      continue;
    }
    if (!ls.error.empty()) {
      reason = ls.error;
    } else if (rt_.stopping()) {
      reason = "simulator shutting down";
    } else if (Clock::now() - ls.progress_at > timeout) {
      reason = "partner '" + partner + "' silent for " + std::to_string(config_.partner_timeout_s) + " s at step " +
               std::to_string(ls.next) + " of " + std::to_string(ls.steps);
    } else {
      const auto last = ls.progress_at;
      ls.changed.wait_for(lock, kResendAfter);
      if (ls.progress_at == last && !ls.write_pending && ls.error.empty() && ls.next < ls.steps) {
        // No progress: the partner may have missed our last steps. The force topic is volatile, so
        // what was written before its reader matched ours (at the start of the first test after a
        // (re)start) is lost. It lacks at most our last two steps (at step 0, our step 0; later, our
        // steps k-1 and k), and a step it already has is ignored, so write both again.
        if (ls.has_prev) (void)dds_write(force_out_.writer().handle(), &ls.prev_out);
        (void)dds_write(force_out_.writer().handle(), &ls.out);
        ++ls.resent;
      }
    }
  }
  ls.active = false;
  ls.sim = nullptr;
  ls.inbox.clear();
  const auto ms = [](Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
  const double total = ms(Clock::now() - t_begin);
  spdlog::debug(
      "test {} lockstep: {:.1f} ms total, plant {:.1f} ms, write {:.1f} ms, wait for partner {:.1f} ms "
      "({} listener calls, {} takes, {} throttled writes, {} re-sends)",
      c.test_id, total, ms(ls.t_plant), ms(ls.t_write), total - ms(ls.t_plant) - ms(ls.t_write), ls.wakeups, ls.takes,
      ls.throttled, ls.resent);
  lock.unlock();
  if (!reason.empty()) return reason;
  window = sim.finish();
  truth = sim.truth();
  return "";
}

void EmaSimNode::publish_truth(const phm_TestCommand& c, const plant::AcquisitionWindow* window,
                               const std::string& abort_reason) {
  phm_SimTruth t{};
  idl::set_string(t.actuator_id, config_.actuator_id);
  t.test_id = c.test_id;
  t.flight_hours = c.flight_hours;
  t.fault_ratio_a = health_.health.fault_ratio[0];
  t.fault_ratio_b = health_.health.fault_ratio[1];
  t.fault_ratio_c = health_.health.fault_ratio[2];
  t.magnet_health = health_.health.magnet_health;
  t.transmission_efficiency_factor = health_.health.efficiency_factor;
  t.winding_temp_c = window ? window->winding_temp_c : health_.winding_temp_c;
  t.aborted = !abort_reason.empty();
  idl::set_string(t.abort_reason, abort_reason.substr(0, 255));
  truth_.write(t);
}

}  // namespace phm::ema_sim
