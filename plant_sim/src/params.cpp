// Parameter defaults, the strict JSON loader and the derived constants.

#include "phm/plant_sim/params.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace phm::plant {
namespace {

struct Field {
  const char* section;
  const char* key;
  double* d = nullptr;
  int* i = nullptr;
};

std::vector<Field> fields(PlantParams& p) {
  return {
      {"epu", "dc_link_voltage_v", &p.epu.dc_link_voltage_v},
      {"epu", "efficiency", &p.epu.efficiency},
      {"epu", "pwm_frequency_hz", &p.epu.pwm_frequency_hz},
      {"motor", "pole_pairs", nullptr, &p.motor.pole_pairs},
      {"motor", "phase_resistance_ohm", &p.motor.phase_resistance_ohm},
      {"motor", "self_inductance_h", &p.motor.self_inductance_h},
      {"motor", "mutual_inductance_h", &p.motor.mutual_inductance_h},
      {"motor", "pm_flux_linkage_wb", &p.motor.pm_flux_linkage_wb},
      {"motor", "flux_5th_harmonic", &p.motor.flux_5th_harmonic},
      {"motor", "rotor_inertia_kgm2", &p.motor.rotor_inertia_kgm2},
      {"motor", "max_speed_rad_s", &p.motor.max_speed_rad_s},
      {"motor", "max_current_a", &p.motor.max_current_a},
      {"motor", "resistance_temp_coeff_per_k", &p.motor.resistance_temp_coeff_per_k},
      {"motor", "reference_temp_c", &p.motor.reference_temp_c},
      {"thermal", "conductance_w_per_k", &p.thermal.conductance_w_per_k},
      {"thermal", "capacitance_j_per_k", &p.thermal.capacitance_j_per_k},
      {"gearbox", "ratio", &p.gearbox.ratio},
      {"gearbox", "inertia_kgm2", &p.gearbox.inertia_kgm2},
      {"gearbox", "efficiency", &p.gearbox.efficiency},
      {"gearbox", "efficiency_temp_coeff_per_k", &p.gearbox.efficiency_temp_coeff_per_k},
      {"gearbox", "static_friction_nm", &p.gearbox.static_friction_nm},
      {"gearbox", "dynamic_friction_nm", &p.gearbox.dynamic_friction_nm},
      {"gearbox", "stribeck_scale", &p.gearbox.stribeck_scale},
      {"gearbox", "quadratic_friction_nm_s2", &p.gearbox.quadratic_friction_nm_s2},
      {"gearbox", "friction_temp_coeff_per_k", &p.gearbox.friction_temp_coeff_per_k},
      {"gearbox", "sign_regularization_rad_s", &p.gearbox.sign_regularization_rad_s},
      {"backlash", "b_min_rad", &p.backlash.b_min_rad},
      {"backlash", "b_max_rad", &p.backlash.b_max_rad},
      {"backlash", "stiffness_nm_per_rad", &p.backlash.stiffness_nm_per_rad},
      {"backlash", "damping_nms_per_rad", &p.backlash.damping_nms_per_rad},
      {"backlash", "smoothing_rad", &p.backlash.smoothing_rad},
      {"screw", "lead_m", &p.screw.lead_m},
      {"screw", "inertia_kgm2", &p.screw.inertia_kgm2},
      {"screw", "rod_mass_kg", &p.screw.rod_mass_kg},
      {"screw", "efficiency", &p.screw.efficiency},
      {"screw", "static_friction_nm", &p.screw.static_friction_nm},
      {"screw", "dynamic_friction_nm", &p.screw.dynamic_friction_nm},
      {"screw", "stribeck_scale", &p.screw.stribeck_scale},
      {"screw", "viscous_friction_nms", &p.screw.viscous_friction_nms},
      {"screw", "friction_temp_coeff_per_k", &p.screw.friction_temp_coeff_per_k},
      {"screw", "sign_regularization_rad_s", &p.screw.sign_regularization_rad_s},
      {"screw", "nominal_force_n", &p.screw.nominal_force_n},
      {"surface", "mass_kg", &p.surface.mass_kg},
      {"surface", "stiffness_n_per_m", &p.surface.stiffness_n_per_m},
      {"surface", "damping_ns_per_m", &p.surface.damping_ns_per_m},
      {"surface", "max_aero_load_n", &p.surface.max_aero_load_n},
      {"sensors", "current_noise_a", &p.sensors.current_noise_a},
      {"sensors", "current_filter_hz", &p.sensors.current_filter_hz},
      {"sensors", "current_range_a", &p.sensors.current_range_a},
      {"sensors", "current_bits", nullptr, &p.sensors.current_bits},
      {"sensors", "voltage_noise_v", &p.sensors.voltage_noise_v},
      {"sensors", "voltage_filter_hz", &p.sensors.voltage_filter_hz},
      {"sensors", "voltage_range_v", &p.sensors.voltage_range_v},
      {"sensors", "voltage_bits", nullptr, &p.sensors.voltage_bits},
      {"sensors", "resolver_bits", nullptr, &p.sensors.resolver_bits},
      {"sensors", "resolver_noise_rad", &p.sensors.resolver_noise_rad},
      {"sensors", "speed_filter_hz", &p.sensors.speed_filter_hz},
      {"sensors", "lvdt_noise_m", &p.sensors.lvdt_noise_m},
      {"sensors", "lvdt_offset_m", &p.sensors.lvdt_offset_m},
      {"sensors", "lvdt_range_m", &p.sensors.lvdt_range_m},
      {"sensors", "lvdt_bits", nullptr, &p.sensors.lvdt_bits},
      {"sensors", "lvdt_filter_hz", &p.sensors.lvdt_filter_hz},
      {"sensors", "force_noise_n", &p.sensors.force_noise_n},
      {"sensors", "force_range_n", &p.sensors.force_range_n},
      {"sensors", "force_bits", nullptr, &p.sensors.force_bits},
      {"sensors", "force_filter_hz", &p.sensors.force_filter_hz},
      {"sensors", "acquisition_rate_hz", &p.sensors.acquisition_rate_hz},
      {"control", "current_bandwidth_hz", &p.control.current_bandwidth_hz},
      {"control", "speed_bandwidth_hz", &p.control.speed_bandwidth_hz},
      {"control", "speed_integral_ratio", &p.control.speed_integral_ratio},
      {"control", "position_bandwidth_hz", &p.control.position_bandwidth_hz},
      {"control", "force_bandwidth_hz", &p.control.force_bandwidth_hz},
      {"control", "force_integral_ratio", &p.control.force_integral_ratio},
      {"control", "force_fighting_gain", &p.control.force_fighting_gain},
      {"control", "outer_loop_rate_hz", &p.control.outer_loop_rate_hz},
      {"fault", "inter_turn_resistance_ohm", &p.fault.inter_turn_resistance_ohm},
      {"test", "duration_s", &p.test.duration_s},
      {"test", "acquisition_start_s", &p.test.acquisition_start_s},
      {"test", "monitored_speed_fraction", &p.test.monitored_speed_fraction},
      {"test", "opposing_force_fraction", &p.test.opposing_force_fraction},
      {"test", "force_ramp_time_s", &p.test.force_ramp_time_s},
      {"test", "initial_rod_position_m", &p.test.initial_rod_position_m},
  };
}

bool is_multiple(double big, double small) {
  const double r = big / small;
  return std::abs(r - std::round(r)) < 1e-9 * std::max(1.0, r) && std::round(r) >= 1.0;
}

}  // namespace

PlantParams default_params() { return PlantParams{}; }

void validate_params(const PlantParams& p) {
  PlantParams copy = p;
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  for (const Field& f : fields(copy)) {
    const std::string name = std::string(f.section) + "." + f.key;
    if (f.d) require(std::isfinite(*f.d), name + " must be finite");
  }
  require(p.epu.dc_link_voltage_v > 0, "epu.dc_link_voltage_v must be > 0");
  require(p.epu.efficiency > 0 && p.epu.efficiency <= 1, "epu.efficiency must be in (0, 1]");
  require(p.epu.pwm_frequency_hz > 0, "epu.pwm_frequency_hz must be > 0");
  require(p.motor.pole_pairs >= 1 && p.motor.pole_pairs <= 32, "motor.pole_pairs must be in [1, 32]");
  require(p.motor.phase_resistance_ohm > 0, "motor.phase_resistance_ohm must be > 0");
  require(p.motor.self_inductance_h > 0, "motor.self_inductance_h must be > 0");
  require(p.motor.mutual_inductance_h < 0 && p.motor.self_inductance_h + 2 * p.motor.mutual_inductance_h > 0,
          "motor.mutual_inductance_h must be negative with L_s + 2 M > 0 (leakage)");
  require(p.motor.pm_flux_linkage_wb > 0, "motor.pm_flux_linkage_wb must be > 0");
  require(std::abs(p.motor.flux_5th_harmonic) < 0.2, "motor.flux_5th_harmonic must be below 0.2 in magnitude");
  require(p.motor.rotor_inertia_kgm2 > 0, "motor.rotor_inertia_kgm2 must be > 0");
  require(p.motor.max_speed_rad_s > 0, "motor.max_speed_rad_s must be > 0");
  require(p.motor.max_current_a > 0, "motor.max_current_a must be > 0");
  require(p.thermal.conductance_w_per_k > 0 && p.thermal.capacitance_j_per_k > 0,
          "thermal conductance and capacitance must be > 0");
  require(p.gearbox.ratio > 0 && p.gearbox.inertia_kgm2 >= 0, "gearbox.ratio must be > 0");
  require(p.gearbox.efficiency > 0 && p.gearbox.efficiency <= 1, "gearbox.efficiency must be in (0, 1]");
  require(p.screw.efficiency > 0 && p.screw.efficiency <= 1, "screw.efficiency must be in (0, 1]");
  require(p.gearbox.static_friction_nm >= p.gearbox.dynamic_friction_nm && p.gearbox.dynamic_friction_nm >= 0,
          "gearbox friction: static >= dynamic >= 0");
  require(p.screw.static_friction_nm >= p.screw.dynamic_friction_nm && p.screw.dynamic_friction_nm >= 0,
          "screw friction: static >= dynamic >= 0");
  require(p.gearbox.stribeck_scale > 0 && p.screw.stribeck_scale > 0, "stribeck_scale (X_F) must be > 0");
  require(p.gearbox.sign_regularization_rad_s > 0 && p.screw.sign_regularization_rad_s > 0,
          "sign_regularization_rad_s must be > 0");
  require(p.backlash.b_max_rad > p.backlash.b_min_rad, "backlash.b_max_rad must exceed b_min_rad");
  require(p.backlash.stiffness_nm_per_rad > 0 && p.backlash.damping_nms_per_rad >= 0,
          "backlash stiffness must be > 0 and damping >= 0");
  require(p.backlash.smoothing_rad > 0 &&
              p.backlash.smoothing_rad < 0.5 * (p.backlash.b_max_rad - p.backlash.b_min_rad),
          "backlash.smoothing_rad must be > 0 and below half the dead band");
  require(p.screw.lead_m > 0 && p.screw.inertia_kgm2 > 0 && p.screw.rod_mass_kg >= 0, "screw lead/inertia must be > 0");
  require(p.screw.nominal_force_n > 0, "screw.nominal_force_n must be > 0");
  require(p.surface.mass_kg > 0 && p.surface.stiffness_n_per_m > 0 && p.surface.damping_ns_per_m >= 0,
          "surface mass and stiffness must be > 0");
  require(p.surface.max_aero_load_n >= 0, "surface.max_aero_load_n must be >= 0");
  require(p.sensors.current_filter_hz > 0 && p.sensors.voltage_filter_hz > 0 && p.sensors.speed_filter_hz > 0 &&
              p.sensors.lvdt_filter_hz > 0 && p.sensors.force_filter_hz > 0,
          "sensor filter cut-offs must be > 0");
  for (int bits : {p.sensors.current_bits, p.sensors.voltage_bits, p.sensors.resolver_bits, p.sensors.lvdt_bits,
                   p.sensors.force_bits})
    require(bits >= 4 && bits <= 24, "sensor bit counts must be in [4, 24]");
  require(p.control.outer_loop_rate_hz > 0, "control.outer_loop_rate_hz must be > 0");
  require(is_multiple(p.epu.pwm_frequency_hz, p.control.outer_loop_rate_hz),
          "epu.pwm_frequency_hz must be an integer multiple of control.outer_loop_rate_hz");
  require(is_multiple(p.sensors.acquisition_rate_hz, p.control.outer_loop_rate_hz),
          "sensors.acquisition_rate_hz must be an integer multiple of control.outer_loop_rate_hz");
  require(is_multiple(p.epu.pwm_frequency_hz, p.sensors.acquisition_rate_hz),
          "epu.pwm_frequency_hz must be an integer multiple of sensors.acquisition_rate_hz");
  require(p.fault.inter_turn_resistance_ohm > 0, "fault.inter_turn_resistance_ohm must be > 0");
  require(p.test.duration_s > 0 && p.test.acquisition_start_s >= 0 && p.test.acquisition_start_s < p.test.duration_s,
          "test: 0 <= acquisition_start_s < duration_s");
  require(is_multiple(p.test.duration_s, 1.0 / p.control.outer_loop_rate_hz),
          "test.duration_s must be a multiple of the outer-loop period");
  require(p.test.monitored_speed_fraction > 0 && p.test.monitored_speed_fraction <= 1,
          "test.monitored_speed_fraction must be in (0, 1]");
  require(p.test.opposing_force_fraction >= 0 && p.test.opposing_force_fraction <= 1,
          "test.opposing_force_fraction must be in [0, 1]");
  require(p.test.force_ramp_time_s > 0, "test.force_ramp_time_s must be > 0");
}

namespace {

PlantParams load_or_throw(const std::string& json_path) {
  std::ifstream in(json_path);
  if (!in) throw std::runtime_error(json_path + ": cannot open parameter file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(json_path + ": JSON parse error: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(json_path + ": top level must be an object of sections");
  PlantParams p;
  const std::vector<Field> table = fields(p);
  std::set<std::string> known;
  for (const Field& f : table) known.insert(std::string(f.section) + "." + f.key);
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key().rfind("_", 0) == 0) continue;  // "_comment" style entries
    if (!it.value().is_object()) throw std::runtime_error(json_path + ": section '" + it.key() + "' must be an object");
    for (auto kt = it.value().begin(); kt != it.value().end(); ++kt) {
      const std::string name = it.key() + "." + kt.key();
      if (!known.count(name)) throw std::runtime_error(json_path + ": unknown parameter '" + name + "'");
    }
  }
  for (const Field& f : table) {
    const std::string name = std::string(f.section) + "." + f.key;
    if (!j.contains(f.section) || !j[f.section].contains(f.key))
      throw std::runtime_error(json_path + ": missing parameter '" + name + "'");
    const nlohmann::json& e = j[f.section][f.key];
    if (!e.is_object() || !e.contains("value") || !e["value"].is_number())
      throw std::runtime_error(json_path + ": '" + name + "' must be {\"value\": number, \"rationale\": ...}");
    if (!e.contains("rationale") || !e["rationale"].is_string() || e["rationale"].get<std::string>().empty())
      throw std::runtime_error(json_path + ": '" + name + "' has no rationale");
    if (f.d) {
      *f.d = e["value"].get<double>();
    } else {
      if (!e["value"].is_number_integer()) throw std::runtime_error(json_path + ": '" + name + "' must be an integer");
      *f.i = e["value"].get<int>();
    }
  }
  try {
    validate_params(p);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(json_path + ": " + e.what());
  }
  return p;
}

}  // namespace

util::Result<PlantParams> load_params(const std::string& json_path) {
  try {
    return load_or_throw(json_path);
  } catch (const std::runtime_error& e) {
    return util::Result<PlantParams>::failure(e.what());
  }
}

bool same_values(const PlantParams& a, const PlantParams& b) {
  PlantParams ca = a, cb = b;
  const std::vector<Field> fa = fields(ca), fb = fields(cb);
  for (std::size_t k = 0; k < fa.size(); ++k) {
    if (fa[k].d && *fa[k].d != *fb[k].d) return false;
    if (fa[k].i && *fa[k].i != *fb[k].i) return false;
  }
  return true;
}

double transmission_ratio_rad_per_m(const PlantParams& p) {
  return p.gearbox.ratio * 2.0 * 3.14159265358979323846 / p.screw.lead_m;
}

double torque_constant_nm_per_a(const PlantParams& p) { return 1.5 * p.motor.pole_pairs * p.motor.pm_flux_linkage_wb; }

}  // namespace phm::plant
