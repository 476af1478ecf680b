// Value types of the plant model's offline API: health state, test options, acquired windows,
// ground truth and the per-step co-simulation exchange.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "phm/plant_sim/normal_variate.hpp"
#include "phm/plant_sim/params.hpp"

namespace phm::plant {

// Eq. 1 at two fidelity levels behind one interface.
enum class InverterLevel { kAveraged, kSwitching };
// Turn-to-turn short: the paper's Eq. 5 or the standard inter-turn model (shorted turns as their
// own loop through R_f, one more state).
enum class FaultModel { kPaperEq5, kInterTurn };
// §4: the monitored actuator follows a position ramp, the opposing one is force-controlled;
// kActiveActive is normal operation (both in position, force-fighting compensation on).
enum class ActuatorRole { kMonitored, kOpposing, kActiveActive };
enum class ExecutionMode { kMonolithic, kCoSimulation };

struct HealthState {
  std::array<double, 3> fault_ratio{0.0, 0.0, 0.0};  // W_f = 1 - w_f per phase (Eq. 5)
  double magnet_health = 1.0;                        // §7: uniform magnet degradation (1 = new)
  double efficiency_factor = 1.0;                    // §7: screw efficiency loss (1 = new)
};

// Integrator of the averaged level (the switching level always uses ARKODE ERK, edge to edge).
// kAuto (default): ARKODE ERKStep (Bogacki-Shampine 3(2), adaptive). An inter-turn fault loop
//   whose time constant is below SolverOptions::quasi_steady_fault_loop_below_s (10 us: W_f below
//   about 1.7e-3 with R_f = 0.05 ohm) is reduced to its quasi-steady state (singular
//   perturbation: its circuit equation with L_ff di_f/dt dropped, solved together with the phase
//   equations). With that reduction disabled (threshold 0), kAuto uses CVODE BDF for such a loop.
// kArkodeErk: ARKODE ERKStep on the full model (no reduction): the reference.
// kCvodeBdf: CVODE BDF with a dense direct solver on the full model (cross-check).
// kExponentialMri (experimental, not validated for the features; docs/plant-model.md): ARKODE
//   MRIStep (MRI-GARK-ERK33a, fixed slow step) whose fast partition is the model's stiff linear
//   part J x (current-sensor filters, the current PI's proportional path, the resistive network
//   with the fault loop, the voltage-sensor filters, the elasto-backlash spring and damper),
//   integrated exactly by matrix exponentials (phi functions of h J, exponential_partition.hpp);
//   the slow partition is f(x) - J x (the split is exact for any J; J is the Jacobian of those
//   couplings at the first state of a regime). A macro step in which the regime changes
//   (backlash contact side, screw power-flow direction, voltage limit, a speed within 20
//   sign-regularisation widths of zero) is redone with ERK. Slow step h / n between outputs and
//   h / (5 n) on the 10 kHz acquisition grid, n = mri_slow_steps_per_macro_step. Measured: the
//   noise-free RMS agrees with kArkodeErk to <= 1e-4 in most tests, but in a low-load test (seed
//   22: a step load that nearly unloads the monitored actuator) it was 3.6 % off at n = 2 and
//   converged only at n = 4, where it is no faster than kAuto. Same quasi-steady reduction as kAuto.
// kArkImex (measured alternative, not the default; docs/plant-model.md "Implicit and IMEX
//   integrators"): ARKODE ARKStep additive RK, the same stiff linear couplings J x as
//   kExponentialMri implicit (ARKStepSetLinear, Jacobian J supplied, SUNLinSol_Dense), the rest
//   f(x) - J x explicit; adaptive, restarted at every controller sample like ERK. Same quasi-steady
//   reduction as kAuto. Order: SolverOptions::imex_order.
// kExponentialRk (the fast path, issue 23; docs/plant-model.md "Fast path"): the same split
//   f = J x + (f - J x) as kExponentialMri (J: the stiff linear couplings per regime, exact by phi
//   functions), integrated by a fixed-step explicit exponential Runge-Kutta method of our own
//   (exponential_rk.hpp: ETD2RK, ETD3RK or Krogstad's ETDRK4, SolverOptions::exp_rk_order) with no
//   SUNDIALS call per step; acquisition points inside a step by its continuous extension. A macro
//   step outside one linear regime runs in a local mode (the nearest regime's J, or the state's
//   own, and shorter steps); only a saturated current PI hands a macro step to the reference ERK.
//   Same quasi-steady reduction as kAuto.
enum class AveragedIntegrator { kAuto, kArkodeErk, kCvodeBdf, kExponentialMri, kArkImex, kExponentialRk };

struct SolverOptions {
  AveragedIntegrator averaged = AveragedIntegrator::kAuto;
  double rtol = 1.0e-4;                 // halving it changes the currents' RMS by far less than 0.1 % (tested)
  double atol_scale = 1.0;              // multiplies the per-state absolute tolerances
  bool reinit_each_macro_step = false;  // restart CVODE at every outer-loop sample
  // kAuto and kExponentialMri: fault-loop time constants below this are treated as quasi-steady
  // (see above); the measured error bound is asserted by test QuasiSteadyFaultLoopMatchesTheFullModel.
  double quasi_steady_fault_loop_below_s = 1.0e-5;
  // kExponentialMri: n, divides its fixed slow step (see above); 4 is the smallest value at which
  // halving the slow step changed the phase RMS by < 0.1 % in every case tried (test
  // ExponentialMriConvergesUnderSlowStepHalving).
  int mri_slow_steps_per_macro_step = 4;
  // kArkImex: 3 (ARK3(2)4L-SA), 4 (ARK4(3)6L-SA) or 5 (ARK5(4)8L-SA).
  int imex_order = 3;
  // kArkImex: false: J = the stiff linear couplings (block diagonal per actuator: electrical 9 x 9,
  // backlash 3 x 3; constant per regime). true: J = each actuator's whole 16 x 16 Jacobian at the
  // start of every macro step (central differences; a W-method-like linearisation).
  bool imex_actuator_jacobian = false;
  // kAuto / kArkodeErk, experiment: > 0 integrates every macro step before the acquisition window
  // (after the first erk_fixed_from_s seconds) with this many fixed ERK steps (no error control).
  int erk_fixed_steps_per_macro_step = 0;
  double erk_fixed_from_s = 0.05;
  // kExponentialRk: order (1-4), fixed steps per macro step outside and inside the acquisition
  // window (outputs between step ends come from the continuous extension). The defaults keep the
  // phase RMS within 0.1 % of the reference on seeds 1-65, where fewer steps failed (1 before the
  // window put seed 22's RMS 0.19 % off, 2 in the window seed 13's 2.1 %; 3 before the window
  // passed, 4 is for a margin); fast_path_test.cpp checks them on 30 further seeds.
  int exp_rk_order = 4;
  int exp_rk_steps_per_macro_step = 4;
  int exp_rk_window_steps_per_macro_step = 3;
  // kExponentialRk: before this time (s), exp_rk_early_steps_per_macro_step steps instead: the
  // closed loop forgets the early integration errors by the window (0.45 s was too late for one
  // feature of the grid, fast_path_test.cpp).
  double exp_rk_early_until_s = 0.3;
  int exp_rk_early_steps_per_macro_step = 1;
  // kExponentialRk, local mode (a macro step outside one linear regime): at least this many steps.
  // 0: such a macro step is integrated by the reference ERK instead.
  int exp_rk_local_steps_per_macro_step = 8;
};

struct TestOptions {
  std::uint64_t seed = 1;
  InverterLevel inverter = InverterLevel::kAveraged;
  FaultModel fault_model = FaultModel::kInterTurn;
  double ambient_temp_c = std::numeric_limits<double>::quiet_NaN();          // NaN: drawn U[-40, 40]
  double initial_winding_temp_c = std::numeric_limits<double>::quiet_NaN();  // NaN: ambient
  bool voltage_sensors = true;
  ExecutionMode execution = ExecutionMode::kMonolithic;
  SolverOptions solver;
  // Sensor-noise variates: Box-Muller (the reference) or the ziggurat (same distribution, other
  // samples, ~10x cheaper; normal_variate.hpp).
  NormalMethod noise = NormalMethod::kBoxMuller;
  bool record_true_waveforms = false;  // fills ActuatorTruth::i_a.. (costs memory, not time)
  bool energy_audit = false;           // averaged level only: integrate every power flow over the test
};
// The two plant paths a run selects (docs/plant-model.md "Fast path"):
//  kReference: the SUNDIALS integrators (kAuto) and Box-Muller noise: what every fast path is
//              tested against;
//  kFast:      kExponentialRk at its defaults and the ziggurat noise (same physics, same noise
//              distribution, other noise samples);
//  kFastReferenceNoise: kExponentialRk with the reference's Box-Muller noise, i.e. the reference's
//              noise samples: a fleet evaluation on it is comparable life by life with one on the
//              reference (docs/plant-model.md "Fast path", fleet level).
enum class PlantPath { kReference, kFast, kFastReferenceNoise };
void apply_plant_path(PlantPath path, TestOptions& options);
// "reference", "fast" or "fast-reference-noise"; throws std::invalid_argument naming the accepted values.
PlantPath parse_plant_path(const std::string& name);
const char* plant_path_name(PlantPath path);

// One actuator's acquired channels over the window (sensor chain: LPF, noise, quantization).
struct AcquisitionWindow {
  double sample_rate_hz = 0.0;
  double start_time_s = 0.0;
  std::vector<float> i_a, i_b, i_c;
  std::vector<float> v_a, v_b, v_c;           // empty without voltage sensors
  std::vector<float> ihat_a, ihat_b, ihat_c;  // theoretical currents from the d-q references (§7)
  double winding_temp_c = 0.0;                // mean winding temperature over the window
};

struct LoadStep {
  double time_s = 0.0;
  double force_n = 0.0;
};

struct ActuatorTruth {
  std::array<double, 3> phase_current_rms_a{};  // noise-free, over the window (ripple included)
  double fault_current_rms_a = 0.0;             // shorted-turn loop (inter-turn model)
  double mean_winding_temp_c = 0.0;
  double mean_rod_force_n = 0.0;      // over the window
  double rms_position_error_m = 0.0;  // monitored role: LVDT truth vs command
  double mean_motor_speed_rad_s = 0.0;
  // TestOptions::record_true_waveforms: the noise-free states at every acquisition point (phase
  // currents, shorted-turn loop current, winding temperature), for comparing integrators.
  std::vector<double> i_a, i_b, i_c, i_f, winding_temp_c;
};

// Energy over the whole test (J). Balance: input = losses + stored_change + load_work.
struct EnergyAudit {
  double electrical_input_j = 0.0;   // sum of pole voltage x phase current, both motors
  double copper_loss_j = 0.0;        // windings incl. the fault resistor
  double friction_loss_j = 0.0;      // Eq. 9 and Eq. 12
  double efficiency_loss_j = 0.0;    // eta_gb and eta_rs
  double damping_loss_j = 0.0;       // backlash contact and surface attachments
  double stored_change_j = 0.0;      // magnetic, kinetic, springs
  double load_work_j = 0.0;          // work done on the aerodynamic load F_A
  double residual_relative() const;  // |input - (losses + stored + work)| / input
};

struct SolverStats {
  long steps = 0;
  long rhs_evals = 0;
  long restarts = 0;
  long error_test_failures = 0;
  long erk_fallback_macro_steps = 0;  // kExponentialMri / kAuto: macro steps redone by the reference ERK
  long exp_rk_local_macro_steps = 0;  // kExponentialRk: macro steps in its local mode
  long jacobian_evals = 0;            // kCvodeBdf, kArkImex
  long linear_setups = 0;             // kCvodeBdf, kArkImex: LU factorisations of I - gamma J
};

struct PairTestResult {
  AcquisitionWindow monitored, opposing;
  ActuatorTruth monitored_truth, opposing_truth;
  HealthState monitored_health, opposing_health;
  double ambient_temp_c = 0.0;
  LoadStep load;
  std::optional<EnergyAudit> energy;
  SolverStats stats;
  double wall_time_s = 0.0;
};

// Per macro step k the two actuators exchange their values at t_k (deterministic protocol:
// advance(k) uses the partner's local_output(k)).
struct Exchange {
  std::uint64_t step = 0;
  double force_sensor_n = 0.0;  // filtered, quantized load-cell reading
  double rod_position_m = 0.0;  // rod state, for the partner's surface replica
  double rod_velocity_mps = 0.0;
};

}  // namespace phm::plant
