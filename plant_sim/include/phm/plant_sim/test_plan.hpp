// The §4.1 random variations of one pre-flight test, drawn from the seed, and the per-actuator
// specification both execution modes (and a future two-process DDS co-simulation) start from.
#pragma once

#include <array>
#include <cstdint>

#include "phm/plant_sim/params.hpp"
#include "phm/plant_sim/types.hpp"

namespace phm::plant {

// §4.1 variations; fixed by the paper, deliberately not part of the parameter file.
inline constexpr double kAmbientMinC = -40.0;
inline constexpr double kAmbientMaxC = 40.0;
inline constexpr double kFrictionSigmaRel = 0.40;   // every friction coefficient incl. temperature law
inline constexpr double kMotorSigmaRel = 0.01;      // R, L_s, M, Lambda
inline constexpr double kLoadSigmaRelOfMax = 0.20;  // step-load amplitude, N(0, 0.2 F_A,max)

struct ActuatorTestSpec {
  PlantParams nominal;  // what the controller is designed on
  PlantParams actual;   // nominal with this test's draws applied
  HealthState health;
  ActuatorRole role = ActuatorRole::kMonitored;
  InverterLevel inverter = InverterLevel::kAveraged;
  FaultModel fault_model = FaultModel::kInterTurn;
  bool voltage_sensors = true;
  double ambient_temp_c = 20.0;
  double initial_winding_temp_c = 20.0;
  LoadStep load;                 // the same in both actuators' specs (it acts on the surface)
  std::uint64_t noise_seed = 0;  // sensor-noise stream of this actuator
  NormalMethod noise_method = NormalMethod::kBoxMuller;
  bool record_true_waveforms = false;
  SolverOptions solver;
};

struct PairTestPlan {
  double ambient_temp_c = 0.0;
  LoadStep load;
  std::array<ActuatorTestSpec, 2> spec;  // [0] monitored, [1] opposing
};

// Deterministic in (params, healths, options): same seed, same plan, bit for bit.
PairTestPlan make_pair_test_plan(const PlantParams& params, const HealthState& monitored, const HealthState& opposing,
                                 const TestOptions& options);

// Macro step h of the outer loops and of the co-simulation exchange.
double macro_step_s(const PlantParams& p);
std::uint64_t macro_steps_per_test(const PlantParams& p);

}  // namespace phm::plant
