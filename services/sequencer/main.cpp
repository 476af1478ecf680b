// phm-sequencer: flies the missions and commands the pre-/post-flight tests of one surface.
#include "sequencer_node.hpp"

int main(int argc, char** argv) {
  phm::service::ShutdownSignals signals;
  phm::service::CommonOptions common;
  phm::sequencer::SequencerConfig c;
  std::vector<std::string> actuators{c.schedule.actuator_a, c.schedule.actuator_b};
  std::string rate = "max";
  CLI::App app{"phm-sequencer: the flight-control computer that flies the missions and commands the tests"};
  phm::service::add_common_options(app, common);
  app.add_option("--surface", c.schedule.surface_id, "surface id");
  app.add_option("--actuators", actuators, "the surface's two actuator ids")->expected(2);
  app.add_option("--seed", c.schedule.seed, "seed of the missions and of every test's variations");
  app.add_option("--rate", rate, "'max', or flight hours per second");
  app.add_option("--hours", c.max_hours, "stop after this many flight hours (0: at end of life)")->check(CLI::NonNegativeNumber);
  app.add_option("--eol-fault-ratio", c.eol_fault_ratio, "fault ratio that ends the run")->check(CLI::Range(0.0, 1.0));
  app.add_option("--test-timeout", c.test_timeout_s, "seconds before an unreported test is aborted")->check(CLI::PositiveNumber);
  app.add_option("--sim-wait", c.sim_wait_s, "seconds to wait for the simulators at start")->check(CLI::PositiveNumber);
  app.add_option("--state-dir", c.state_dir, "directory of the embedded state store");
  PHM_CLI_PARSE(app, argc, argv);
  return phm::service::guarded_main("phm-sequencer", [&] {
    phm::service::load_config(common);
    phm::service::setup_logging("phm-sequencer", common.log_level);
    if (common.instance.empty()) common.instance = c.schedule.surface_id;
    c.schedule.actuator_a = actuators.at(0);
    c.schedule.actuator_b = actuators.at(1);
    if (c.schedule.actuator_a == c.schedule.actuator_b) throw phm::service::ConfigError("the two actuators must differ");
    if (rate != "max") {
      try {
        c.rate_h_per_s = std::stod(rate);
      } catch (const std::exception&) {
        throw phm::service::ConfigError("--rate must be 'max' or a positive number, not '" + rate + "'");
      }
      if (!(c.rate_h_per_s > 0.0)) throw phm::service::ConfigError("--rate must be positive");
    }
    phm::service::ServiceRuntime rt("phm-sequencer", common, signals);
    phm::sequencer::SequencerNode node(rt, std::move(c));
    rt.ready();
    return rt.run();
  });
}
