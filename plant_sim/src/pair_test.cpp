// Monolithic pair run, the offline entry point and the waveform CSV writer.

#include "phm/plant_sim/pair_test.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "phm/plant_sim/actuator_model.hpp"
#include "phm/plant_sim/cosim.hpp"
#include "plant_system.hpp"

namespace phm::plant {

double EnergyAudit::residual_relative() const {
  const double out = copper_loss_j + friction_loss_j + efficiency_loss_j + damping_loss_j + stored_change_j +
                     load_work_j;
  return std::abs(electrical_input_j - out) / std::max(std::abs(electrical_input_j), 1e-12);
}

PairTestResult run_pair_test_monolithic(const PairTestPlan& plan, bool energy_audit) {
  const auto start = std::chrono::steady_clock::now();
  ActuatorModel mon(plan.spec[0]);
  ActuatorModel opp(plan.spec[1]);
  detail::PlantSystem system({&mon, &opp}, energy_audit);
  const std::uint64_t steps = macro_steps_per_test(plan.spec[0].nominal);
  const double h = macro_step_s(plan.spec[0].nominal);
  system.sample_sensors(0);
  for (std::uint64_t k = 0; k < steps; ++k) {
    const Exchange e0 = system.output(0, k);
    const Exchange e1 = system.output(1, k);
    const double t = static_cast<double>(k) * h;
    mon.update_outer_loops(t, e1);
    opp.update_outer_loops(t, e0);
    system.advance(k);
    system.sample_sensors(k + 1);
  }
  PairTestResult r;
  r.monitored = mon.take_window();
  r.opposing = opp.take_window();
  r.monitored_truth = mon.truth();
  r.opposing_truth = opp.truth();
  r.monitored_health = plan.spec[0].health;
  r.opposing_health = plan.spec[1].health;
  r.ambient_temp_c = plan.ambient_temp_c;
  r.load = plan.load;
  if (energy_audit) r.energy = system.energy();
  r.stats = system.stats();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

PairTestResult run_pair_test(const PlantParams& params, const HealthState& monitored, const HealthState& opposing,
                             const TestOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.execution == ExecutionMode::kCoSimulation && options.energy_audit)
    throw std::invalid_argument("energy audit requires the monolithic execution mode");
  const PairTestPlan plan = make_pair_test_plan(params, monitored, opposing, options);
  PairTestResult r = options.execution == ExecutionMode::kMonolithic
                         ? run_pair_test_monolithic(plan, options.energy_audit)
                         : run_pair_test_cosim(plan);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void write_waveforms_csv(const PairTestResult& result, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  const AcquisitionWindow* w[2] = {&result.monitored, &result.opposing};
  const char* tag[2] = {"mon", "opp"};
  out << "t_s";
  for (int a = 0; a < 2; ++a) {
    out << ',' << tag[a] << "_i_a," << tag[a] << "_i_b," << tag[a] << "_i_c";
    if (!w[a]->v_a.empty()) out << ',' << tag[a] << "_v_a," << tag[a] << "_v_b," << tag[a] << "_v_c";
    out << ',' << tag[a] << "_ihat_a," << tag[a] << "_ihat_b," << tag[a] << "_ihat_c";
  }
  out << '\n' << std::setprecision(7);
  const std::size_t n = result.monitored.i_a.size();
  for (std::size_t s = 0; s < n; ++s) {
    out << result.monitored.start_time_s + static_cast<double>(s) / result.monitored.sample_rate_hz;
    for (int a = 0; a < 2; ++a) {
      out << ',' << w[a]->i_a[s] << ',' << w[a]->i_b[s] << ',' << w[a]->i_c[s];
      if (!w[a]->v_a.empty()) out << ',' << w[a]->v_a[s] << ',' << w[a]->v_b[s] << ',' << w[a]->v_c[s];
      out << ',' << w[a]->ihat_a[s] << ',' << w[a]->ihat_b[s] << ',' << w[a]->ihat_c[s];
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace phm::plant
