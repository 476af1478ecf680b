// Co-simulation side and the in-process runner (see cosim.hpp for the protocol).

#include "phm/plant_sim/cosim.hpp"

#include <chrono>
#include <stdexcept>

#include "phm/plant_sim/actuator_model.hpp"
#include "plant_system.hpp"

namespace phm::plant {

CoSimActuator::CoSimActuator() = default;
CoSimActuator::~CoSimActuator() = default;
CoSimActuator::CoSimActuator(CoSimActuator&&) noexcept = default;
CoSimActuator& CoSimActuator::operator=(CoSimActuator&&) noexcept = default;

void CoSimActuator::begin_test(ActuatorRole role, const ActuatorTestSpec& spec) {
  ActuatorTestSpec s = spec;
  s.role = role;
  system_.reset();
  model_ = std::make_unique<ActuatorModel>(s);
  system_ = std::make_unique<detail::PlantSystem>(std::vector<ActuatorModel*>{model_.get()}, false);
  steps_ = macro_steps_per_test(s.nominal);
  next_step_ = 0;
  system_->sample_sensors(0);
}

Exchange CoSimActuator::local_output(std::uint64_t step) const {
  if (!system_) throw std::logic_error("CoSimActuator: begin_test first");
  if (step != next_step_) throw std::logic_error("CoSimActuator::local_output: out-of-order step");
  return system_->output(0, step);
}

void CoSimActuator::advance(std::uint64_t step, const Exchange& partner) {
  if (!system_) throw std::logic_error("CoSimActuator: begin_test first");
  if (step != next_step_ || step >= steps_) throw std::logic_error("CoSimActuator::advance: out-of-order step");
  if (partner.step != step) throw std::invalid_argument("CoSimActuator::advance: partner value is for another step");
  const double t = static_cast<double>(step) * macro_step_s(model_->spec().nominal);
  model_->update_outer_loops(t, partner);
  system_->set_partner(partner);
  system_->advance(step);
  system_->sample_sensors(step + 1);
  ++next_step_;
}

AcquisitionWindow CoSimActuator::finish() {
  if (!system_) throw std::logic_error("CoSimActuator: begin_test first");
  if (next_step_ != steps_) throw std::logic_error("CoSimActuator::finish: test not complete");
  return model_->take_window();
}

ActuatorTruth CoSimActuator::truth() const { return model_ ? model_->truth() : ActuatorTruth{}; }
SolverStats CoSimActuator::stats() const { return system_ ? system_->stats() : SolverStats{}; }

PairTestResult run_pair_test_cosim(const PairTestPlan& plan) {
  const auto start = std::chrono::steady_clock::now();
  CoSimActuator mon, opp;
  mon.begin_test(ActuatorRole::kMonitored, plan.spec[0]);
  opp.begin_test(ActuatorRole::kOpposing, plan.spec[1]);
  for (std::uint64_t k = 0; k < mon.steps_per_test(); ++k) {
    const Exchange a = mon.local_output(k);
    const Exchange b = opp.local_output(k);
    mon.advance(k, b);
    opp.advance(k, a);
  }
  PairTestResult r;
  r.monitored_truth = mon.truth();
  r.opposing_truth = opp.truth();
  r.monitored = mon.finish();
  r.opposing = opp.finish();
  r.monitored_health = plan.spec[0].health;
  r.opposing_health = plan.spec[1].health;
  r.ambient_temp_c = plan.ambient_temp_c;
  r.load = plan.load;
  const SolverStats a = mon.stats(), b = opp.stats();
  r.stats = SolverStats{a.steps + b.steps, a.rhs_evals + b.rhs_evals, a.restarts + b.restarts,
                        a.error_test_failures + b.error_test_failures,
                        a.erk_fallback_macro_steps + b.erk_fallback_macro_steps};
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace phm::plant
