// Parameters of one EMA of the active-active aileron pair and of the surface it drives
// (paper §2-§3). Every field is a physical value with its unit in the name; the documented
// values and their rationale live in plant_sim/params/aileron_ema.json, which must load to
// exactly default_params() (tested).
#pragma once

#include "phm/util/result.hpp"

#include <string>

namespace phm::plant {

struct EpuParams {
  double dc_link_voltage_v = 270.0;   // Eq. 1 V_dc
  double efficiency = 0.97;           // Eq. 1 eta_EPU
  double pwm_frequency_hz = 20000.0;  // triangular bipolar carrier
};

struct MotorParams {
  int pole_pairs = 4;                    // Z_p (Eq. 3)
  double phase_resistance_ohm = 0.35;    // R at reference_temp_c (Eq. 2)
  double self_inductance_h = 1.3e-3;     // L_aa = L_bb = L_cc (Eq. 2)
  double mutual_inductance_h = -0.5e-3;  // L_ab = L_bc = L_ac (Eq. 2)
  double pm_flux_linkage_wb = 0.0427;    // peak PM flux linkage per phase
  double flux_5th_harmonic = 0.01;       // position-dependent flux shape
  double rotor_inertia_kgm2 = 1.2e-4;
  double max_speed_rad_s = 500.0;                // no-load speed limit used by the test (§4)
  double max_current_a = 30.0;                   // q-axis current limit (peak)
  double resistance_temp_coeff_per_k = 0.00393;  // copper
  double reference_temp_c = 20.0;
};

struct ThermalParams {
  double conductance_w_per_k = 1.2;    // H_th (Eq. 4)
  double capacitance_j_per_k = 150.0;  // C_th (Eq. 4)
};

struct GearboxParams {
  double ratio = 4.0;            // tau (Eq. 8)
  double inertia_kgm2 = 3.0e-5;  // gearbox, referred to the motor shaft
  double efficiency = 0.95;      // eta_gb at reference temperature (Eq. 8)
  double efficiency_temp_coeff_per_k = 3.0e-4;
  double static_friction_nm = 0.06;          // T_fr,gbS (Eq. 9)
  double dynamic_friction_nm = 0.04;         // T_fr,gbD (Eq. 9)
  double stribeck_scale = 10.0;              // X_F (Eq. 9), 1/(N m rad/s)
  double quadratic_friction_nm_s2 = 2.0e-7;  // c_gb (Eq. 9), N m/(rad/s)^2
  double friction_temp_coeff_per_k = 0.006;  // friction growth per kelvin below reference
  double sign_regularization_rad_s = 0.05;   // stick-slip regularisation width
};

struct BacklashParams {
  double b_min_rad = -7.3e-4;  // Eq. 10, at the gearbox output
  double b_max_rad = 7.3e-4;
  double stiffness_nm_per_rad = 3.0e4;  // k (Eq. 10)
  double damping_nms_per_rad = 0.3;     // c (Eq. 10)
  double smoothing_rad = 1.5e-5;        // width of the smoothed contact corner
};

struct ScrewParams {
  double lead_m = 0.01;                  // p (Eq. 11)
  double inertia_kgm2 = 6.6e-5;          // J_rs (Eq. 11)
  double rod_mass_kg = 1.5;              // added to J_rs through (p/2pi)^2
  double efficiency = 0.90;              // eta_rs (Eq. 11)
  double static_friction_nm = 0.35;      // T_fr,rsS (Eq. 12)
  double dynamic_friction_nm = 0.25;     // T_fr,rsD (Eq. 12)
  double stribeck_scale = 2.0;           // X_F (Eq. 12)
  double viscous_friction_nms = 1.0e-3;  // c_rs (Eq. 12)
  double friction_temp_coeff_per_k = 0.006;
  double sign_regularization_rad_s = 0.02;
  double nominal_force_n = 10000.0;  // rated (stall) force of one actuator
};

struct SurfaceParams {
  double mass_kg = 50.0;             // m_s (Eq. 13)
  double stiffness_n_per_m = 5.0e6;  // k_s per attachment (Eq. 13)
  double damping_ns_per_m = 1118.0;  // c_s per attachment (Eq. 13)
  double max_aero_load_n = 10000.0;  // maximum F_A (Eq. 13), sets the §4.1 step-load sigma
};

struct SensorParams {
  double current_noise_a = 0.05;
  double current_filter_hz = 5000.0;
  double current_range_a = 50.0;
  int current_bits = 12;
  double voltage_noise_v = 0.3;
  double voltage_filter_hz = 1000.0;
  double voltage_range_v = 400.0;
  int voltage_bits = 12;
  int resolver_bits = 16;
  double resolver_noise_rad = 5.0e-5;
  double speed_filter_hz = 300.0;
  double lvdt_noise_m = 5.0e-6;
  double lvdt_offset_m = 0.0;  // calibration offset (rigging error) of this unit's LVDT
  double lvdt_range_m = 0.075;
  int lvdt_bits = 16;
  double lvdt_filter_hz = 200.0;
  double force_noise_n = 15.0;
  double force_range_n = 25000.0;
  int force_bits = 16;
  double force_filter_hz = 200.0;
  double acquisition_rate_hz = 10000.0;
};

struct ControlParams {
  double current_bandwidth_hz = 600.0;
  double speed_bandwidth_hz = 30.0;
  double speed_integral_ratio = 0.25;  // Ki/Kp of the speed PI as a fraction of its bandwidth
  double position_bandwidth_hz = 5.0;
  double force_bandwidth_hz = 10.0;
  double force_integral_ratio = 0.2;
  double force_fighting_gain = 0.3;    // fraction of the force-loop gain used for equalisation
  double outer_loop_rate_hz = 2000.0;  // speed/position/force loops = co-simulation exchange rate
};

struct FaultParams {
  double inter_turn_resistance_ohm = 0.05;  // R_f of the shorted-turn loop
};

struct TestProfileParams {
  double duration_s = 1.0;                // §4: 1-second test
  double acquisition_start_s = 0.5;       // §4: acquisition over the last 0.5 s
  double monitored_speed_fraction = 0.2;  // §4: ramp at 20 % of the motor's maximum speed
  double opposing_force_fraction = 0.4;   // §4: force ramp saturated at 40 % of nominal
  double force_ramp_time_s = 0.25;
  double initial_rod_position_m = -0.02;
};

struct PlantParams {
  EpuParams epu;
  MotorParams motor;
  ThermalParams thermal;
  GearboxParams gearbox;
  BacklashParams backlash;
  ScrewParams screw;
  SurfaceParams surface;
  SensorParams sensors;
  ControlParams control;
  FaultParams fault;
  TestProfileParams test;
};

// The documented regional-transport aileron EMA (identical to plant_sim/params/aileron_ema.json).
PlantParams default_params();

// Reads a parameter file: {"section": {"key": {"value": number, "unit": "...", "rationale": "..."}}}.
// Every key of PlantParams must be present, unknown keys are rejected, and values are range-checked.
// The parameters, or "<path>: <what is wrong>" on any problem.
[[nodiscard]] util::Result<PlantParams> load_params(const std::string& json_path);

// Throws std::invalid_argument naming the first inconsistent value: a broken contract where parameters
// are used (make_pair_test_plan); load_params reports it as its Result.
void validate_params(const PlantParams& p);

// Compares every field exactly (for tests and round-trip checks).
bool same_values(const PlantParams& a, const PlantParams& b);

// Derived quantities used across the model.
double transmission_ratio_rad_per_m(const PlantParams& p);  // tau * 2 pi / lead (= 2.51 rad/mm)
double torque_constant_nm_per_a(const PlantParams& p);      // 3/2 Z_p Lambda (peak-current basis)

}  // namespace phm::plant
