// ema_sim_node.cpp: see ema_sim_node.hpp.
#include "ema_sim_node.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/plant_sim/test_plan.hpp"

#include <cmath>

namespace phm::ema_sim {

namespace {
constexpr const char* kNs = "ema_sim";
}

EmaSimNode::EmaSimNode(service::ServiceRuntime& runtime, EmaSimConfig config)
    : rt_(runtime),
      config_(std::move(config)),
      health_(ActuatorHealth::initial(config_.scenario)),
      commands_(runtime.participant()),
      force_in_(runtime.participant()),
      force_out_(runtime.participant()),
      windows_(runtime.participant()),
      truth_(runtime.participant()),
      lockstep_ws_(runtime.participant()) {
  if (!config_.state_dir.empty()) {
    store_ = std::make_unique<state::StateStore>(std::filesystem::path(config_.state_dir) /
                                                 ("ema_sim_" + config_.actuator_id + ".db"));
    if (auto saved = store_->get(kNs, config_.actuator_id)) {
      const nlohmann::json j = nlohmann::json::parse(*saved);
      health_ = ActuatorHealth::deserialize(j.at("health").get<std::string>());
      last_test_id_ = j.at("last_test_id").get<uint64_t>();
      spdlog::info("restored '{}' after {:.1f} operated hours (W_f = {:.4g}, {:.4g}, {:.4g})", config_.actuator_id,
                   health_.operated_h, health_.health.fault_ratio[0], health_.health.fault_ratio[1],
                   health_.health.fault_ratio[2]);
    }
  }
  lockstep_ws_.attach(force_in_.condition(), 1);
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
    rt_.count_rejected("out_of_order_test_id: test " + std::to_string(c.test_id) + " after " + std::to_string(last_test_id_));
    return;
  }
  last_test_id_ = c.test_id;
  // Age the windings by the segments flown since the previous check (Eq. 4, Eq. 7).
  std::vector<SegmentInput> segs;
  for (uint32_t i = 0; c.segments._buffer != nullptr && i < c.segments._length; ++i) {
    const phm_MissionSegment& m = c.segments._buffer[i];
    if (!(std::isfinite(m.duration_h) && m.duration_h >= 0.0 && m.duration_h < 24.0 && std::isfinite(m.ambient_start_c) &&
          std::isfinite(m.ambient_end_c) && std::isfinite(m.load_fraction) && m.load_fraction >= 0.0 && m.load_fraction <= 1.0)) {
      rt_.count_rejected("bad_segment: mission segment out of range");
      continue;
    }
    segs.push_back(SegmentInput{m.duration_h, m.ambient_start_c, m.ambient_end_c, m.load_fraction, m.mission});
  }
  apply_missions(health_, config_.scenario, config_.law, config_.params, segs);
  persist();

  const bool is_monitored = monitored == me;
  plant::AcquisitionWindow window;
  plant::ActuatorTruth truth;
  const std::string reason = run_test(c, is_monitored ? plant::ActuatorRole::kMonitored : plant::ActuatorRole::kOpposing,
                                      is_monitored ? opposing : monitored, window, truth);
  if (!reason.empty()) {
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
  plant::TestOptions opt;
  opt.seed = c.seed;
  opt.inverter = config_.inverter;
  opt.fault_model = config_.fault_model;
  opt.ambient_temp_c = c.ambient_temp_c;
  opt.voltage_sensors = config_.voltage_sensors;
  opt.execution = plant::ExecutionMode::kCoSimulation;
  // Both processes draw the same plan from the command's seed; each takes its own actuator's spec.
  const bool monitored = role == plant::ActuatorRole::kMonitored;
  const plant::HealthState healthy{};
  const plant::PairTestPlan plan = plant::make_pair_test_plan(config_.params, monitored ? health_.health : healthy,
                                                              monitored ? healthy : health_.health, opt);
  plant::CoSimActuator sim;
  sim.begin_test(role, plan.spec[monitored ? 0 : 1]);
  const uint64_t steps = sim.steps_per_test();
  const double h = plant::macro_step_s(config_.params);
  std::map<uint64_t, plant::Exchange> inbox;
  const auto timeout = std::chrono::duration<double>(config_.partner_timeout_s);
  for (uint64_t k = 0; k < steps; ++k) {
    const plant::Exchange mine = sim.local_output(k);
    phm_ForceSample f{};
    idl::set_string(f.actuator_id, config_.actuator_id);
    idl::set_string(f.surface_id, config_.surface_id);
    f.test_id = c.test_id;
    f.step = k;
    f.time_s = static_cast<double>(k) * h;
    f.force_n = mine.force_sensor_n;
    f.rod_position_m = mine.rod_position_m;
    f.rod_velocity_m_s = mine.rod_velocity_mps;
    force_out_.write(f);
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!inbox.count(k)) {
      if (rt_.stopping()) return "simulator shutting down";
      if (std::chrono::steady_clock::now() > deadline) {
        return "partner '" + partner + "' silent for " + std::to_string(config_.partner_timeout_s) + " s at step " +
               std::to_string(k) + " of " + std::to_string(steps);
      }
      lockstep_ws_.wait(std::chrono::milliseconds(50));
      force_in_.reader().take_each([&](const phm_ForceSample& s, const dds_sample_info_t&) {
        if (s.test_id != c.test_id || idl::get_string(s.actuator_id) != partner) return;
        inbox[s.step] = plant::Exchange{s.step, s.force_n, s.rod_position_m, s.rod_velocity_m_s};
      });
    }
    sim.advance(k, inbox.at(k));
    inbox.erase(k);
  }
  window = sim.finish();
  truth = sim.truth();
  return "";
}

void EmaSimNode::publish_truth(const phm_TestCommand& c, const plant::AcquisitionWindow* window, const std::string& abort_reason) {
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
