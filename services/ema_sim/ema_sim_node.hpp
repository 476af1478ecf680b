// ema_sim_node.hpp: phm-ema-sim, one simulated actuator on the bus (paper Fig. 1).
//
// The process owns one actuator of a surface: its plant model (plant_sim's CoSimActuator), its
// health state and degradation history (Eq. 4, Eq. 7, persisted in the state store). On a
// TestCommand naming it, it ages its windings by the mission segments the command carries, then runs
// the §4 test in the commanded role in lockstep with its partner process: at every macro step k it
// publishes its force-sensor and rod state on phm_force and advances only when the partner's step k
// has arrived, so each process sees the other's force as the real actuator does. Then it publishes
// its acquisition window on phm_phase_currents and its ground truth on phm_sim_truth. A partner that
// is missing or dies aborts the test after partner_timeout_s with a clear status, never a hang.
//
// The lockstep is driven from the force reader's data-available listener, i.e. on Cyclone's receive
// thread: the partner's step k arrives, the listener advances the plant by one macro step and writes
// step k+1, with no hand-over to another thread (one thread wake-up per exchange instead of two). The
// loop thread starts the test, then only waits for its end, an error or the partner's silence. The
// force endpoints ignore the process's own participant, so its own writes never reach its reader.
#pragma once

#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/ema_sim/degradation.hpp"
#include "phm/ema_sim/scenario.hpp"
#include "phm/ema_sim/test_command.hpp"
#include "phm/plant_sim/cosim.hpp"
#include "phm/plant_sim/params.hpp"

#include <map>
#include <memory>

namespace phm::ema_sim {

struct EmaSimConfig {
  std::string actuator_id;
  std::string surface_id;
  ActuatorScenario scenario;  // this actuator's part of the scenario
  plant::PlantParams params = plant::default_params();
  PlantSettings plant;  // keys inverter, fault_model, plant
  DegradationLaw law = default_law();
  double partner_timeout_s = 3.0;
  std::string state_dir;

  // Its keys (docs/services/ema-sim.md, "Configuration"), and the rules between them (service::node_main):
  // finish() reads the scenario and parameter files the keys name.
  void declare(service::Parameters& p);
  void finish(const service::Parameters& p, service::CommonOptions& common);

 private:
  // The keys read into these; finish() turns them into the members above.
  std::string scenario_file_, params_file_, inverter_ = "averaged", fault_model_ = "inter-turn", plant_ = "reference";
};

// The words of the keys and of run-test's options; ConfigError on another.
plant::InverterLevel parse_inverter(const std::string& s);
plant::FaultModel parse_fault_model(const std::string& s);
// The plant parameter file (empty: the built-in aileron EMA); ConfigError when it cannot be read.
plant::PlantParams load_plant_params(const std::string& path);

class EmaSimNode {
 public:
  using Config = EmaSimConfig;
  EmaSimNode(service::ServiceRuntime& runtime, EmaSimConfig config);
  ~EmaSimNode();
  EmaSimNode(const EmaSimNode&) = delete;
  EmaSimNode& operator=(const EmaSimNode&) = delete;

 private:
  void on_command(const phm_TestCommand& c);
  // Runs the lockstep test; returns an abort reason, or empty on success.
  std::string run_test(const phm_TestCommand& c, plant::ActuatorRole role, const std::string& partner,
                       plant::AcquisitionWindow& window, plant::ActuatorTruth& truth);
  void publish_truth(const phm_TestCommand& c, const plant::AcquisitionWindow* window, const std::string& abort_reason);
  void persist();
  struct Lockstep;
  static void on_force_available(dds_entity_t reader, void* self) noexcept;
  // With lockstep_->mutex held. A failure of the plant, or a partner sample that is not finite, sets
  // the lockstep's error (the test is aborted with it on phm_sim_truth); nothing throws from the plant.
  void pump_lockstep();

  service::ServiceRuntime& rt_;
  EmaSimConfig config_;
  std::unique_ptr<state::StateStore> store_;
  ActuatorHealth health_;
  uint64_t last_test_id_ = 0;
  std::unique_ptr<Lockstep> lockstep_;  // before force_in_: the reader (and its listener) goes first
  dds::Subscription<phm_TestCommand> commands_;
  dds::Subscription<phm_ForceSample> force_in_;
  dds::Publisher<phm_ForceSample> force_out_;
  dds::Publisher<phm_PhaseCurrentWindow> windows_;
  dds::Publisher<phm_SimTruth> truth_;
  dds_listener_t* force_listener_ = nullptr;
};

}  // namespace phm::ema_sim
