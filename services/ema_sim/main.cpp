// phm-ema-sim: one simulated EMA on the bus, or one §4 test offline.
//
//   phm-ema-sim --actuator ema_l1 --surface aileron_l [--scenario FILE] [--state-dir DIR]
//   phm-ema-sim run-test --fault-ratio 0.3 [--phase a] [--seed 7] [--inverter averaged|switching]
//               [--fault-model inter-turn|eq5] [--csv waves.csv] --json
//   phm-ema-sim life --scenario FILE... [--eol-fault-ratio 0.6]   (lives without the plant)
#include "ema_sim_node.hpp"

#include "phm/ema_sim/life.hpp"
#include "phm/feature/features.hpp"
#include "phm/plant_sim/pair_test.hpp"

#include <iostream>

namespace {

using namespace phm;

struct RunTestOptions {
  double fault_ratio = 0.0;
  std::string phase = "a";
  uint64_t seed = 1;
  std::string inverter = "averaged";
  std::string fault_model = "inter-turn";
  std::string csv;
  bool json = false;
  bool cosim = false;
  std::string plant = "reference";
  double ambient_c = std::numeric_limits<double>::quiet_NaN();
  std::string params;
};

int run_test(const RunTestOptions& o) {
  if (o.phase != "a" && o.phase != "b" && o.phase != "c") throw service::ConfigError("--phase must be a, b or c");
  plant::HealthState mon;
  mon.fault_ratio[static_cast<std::size_t>(o.phase[0] - 'a')] = o.fault_ratio;
  plant::TestOptions opt;
  opt.seed = o.seed;
  opt.inverter = ema_sim::parse_inverter(o.inverter);
  opt.fault_model = ema_sim::parse_fault_model(o.fault_model);
  opt.ambient_temp_c = o.ambient_c;
  opt.execution = o.cosim ? plant::ExecutionMode::kCoSimulation : plant::ExecutionMode::kMonolithic;
  plant::apply_plant_path(plant::parse_plant_path(o.plant), opt);
  const plant::PairTestResult r = plant::run_pair_test(ema_sim::load_plant_params(o.params), mon, plant::HealthState{},
                                                       opt);
  if (!o.csv.empty()) plant::write_waveforms_csv(r, o.csv);
  const feature::WindowView w = feature::make_view(r.monitored, "offline");
  const feature::Features f = feature::compute_features(w, feature::FeatureOptions{});
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j{{"fault_ratio", o.fault_ratio},
                   {"phase", o.phase},
                   {"seed", o.seed},
                   {"inverter", o.inverter},
                   {"fault_model", o.fault_model},
                   {"rms_a", {f.rms_a[0], f.rms_a[1], f.rms_a[2]}},
                   {"fault_current_rms_a", r.monitored_truth.fault_current_rms_a},
                   {"winding_temp_c", r.monitored.winding_temp_c},
                   {"ambient_temp_c", r.ambient_temp_c},
                   {"samples", r.monitored.i_a.size()},
                   {"sample_rate_hz", r.monitored.sample_rate_hz},
                   {"wall_time_s", r.wall_time_s}};
  for (const feature::FeatureInfo& i : feature::kFeatureTable) j[std::string(i.json_key)] = num(f.*i.member);
  if (o.json) {
    std::cout << j.dump() << '\n';
  } else {
    std::cout << j.dump(2) << '\n';
  }
  return service::kExitOk;
}

// The life of each degrading actuator of each scenario (life.hpp), one JSON object per line.
int print_lives(const std::vector<std::string>& files, double eol, const std::string& params_file) {
  const plant::PlantParams params = ema_sim::load_plant_params(params_file);
  const ema_sim::DegradationLaw law = ema_sim::default_law();
  for (const std::string& file : files) {
    const util::Result<ema_sim::Scenario> loaded = ema_sim::load_scenario(file);
    if (!loaded) throw service::ConfigError(loaded.error);
    const ema_sim::Scenario& s = *loaded;
    for (const ema_sim::ActuatorScenario& a : s.actuators) {
      if (!a.fault_phase) continue;
      ema_sim::LifeOptions lo;
      lo.end_of_life_fault_ratio = eol;
      const ema_sim::LifeResult r = ema_sim::life_of(a, s.seed, law, params, lo);
      nlohmann::json j{{"scenario", file},
                       {"seed", s.seed},
                       {"surface", s.surface},
                       {"actuator", a.id},
                       {"fault_phase", std::string(1, static_cast<char>('a' + *a.fault_phase))},
                       {"degradation_speed", a.degradation_speed},
                       {"magnet_health", a.magnet_health},
                       {"efficiency_factor", a.efficiency_factor},
                       {"eol_fault_ratio", eol},
                       {"life_h", r.life_h ? nlohmann::json(*r.life_h) : nlohmann::json(nullptr)},
                       {"missions", r.missions},
                       {"mean_winding_temp_c", r.mean_winding_temp_c},
                       {"mean_arrhenius_factor", r.mean_arrhenius_factor},
                       {"alpha_per_c", law.alpha_per_c},
                       {"beta_per_h", law.beta_per_h}};
      std::cout << j.dump() << '\n';
    }
  }
  return service::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  service::ShutdownSignals signals;
  service::CommonOptions common;
  ema_sim::EmaSimConfig c;
  service::Parameters params("phm-ema-sim");
  RunTestOptions rt_opt;
  CLI::App app{"phm-ema-sim: one simulated electro-mechanical actuator (bus mode), or one test offline (run-test)"};
  service::add_common_options(app, params, common);
  c.declare(params);
  params.add_to(app);
  auto* offline = app.add_subcommand("run-test", "run one pre-flight test offline (no DDS) and print its features");
  offline->add_option("--fault-ratio", rt_opt.fault_ratio, "W_f of the monitored actuator")
      ->check(CLI::Range(0.0, 0.95));
  offline->add_option("--phase", rt_opt.phase, "faulted phase: a, b or c");
  offline->add_option("--seed", rt_opt.seed, "seed of the §4.1 variations");
  offline->add_option("--inverter", rt_opt.inverter, "averaged or switching");
  offline->add_option("--fault-model", rt_opt.fault_model, "inter-turn or eq5");
  offline->add_option("--plant", rt_opt.plant, "plant path: reference, fast or fast-reference-noise")
      ->check(CLI::IsMember({"reference", "fast", "fast-reference-noise"}));
  offline->add_option("--ambient", rt_opt.ambient_c, "ambient temperature, °C (default: drawn from the seed)");
  offline->add_option("--params", rt_opt.params, "plant parameter file");
  offline->add_option("--csv", rt_opt.csv, "write the sampled waveforms to this CSV file");
  offline->add_flag("--json", rt_opt.json, "one JSON object on one line");
  offline->add_flag("--cosim", rt_opt.cosim, "run the pair as two co-simulated actuators");
  std::vector<std::string> life_files;
  double life_eol = 0.6;
  std::string life_params;
  auto* life = app.add_subcommand("life", "print the life of each scenario's degrading actuator (no plant, no DDS)");
  life->add_option("--scenario", life_files, "scenario files")->required()->expected(1, 1000);
  life->add_option("--eol-fault-ratio", life_eol, "end of life (§6.1)")->check(CLI::Range(1e-6, 0.95));
  life->add_option("--params", life_params, "plant parameter file");
  PHM_CLI_PARSE(app, argc, argv);

  if (life->parsed()) {
    return service::guarded_main("phm-ema-sim", [&] {
      service::setup_logging("phm-ema-sim", common.log_level);
      return print_lives(life_files, life_eol, life_params);
    });
  }
  if (offline->parsed()) {
    return service::guarded_main("phm-ema-sim", [&] {
      service::setup_logging("phm-ema-sim", common.log_level);
      return run_test(rt_opt);
    });
  }
  return service::run_node<ema_sim::EmaSimNode>("phm-ema-sim", signals, params, common, c);
}
