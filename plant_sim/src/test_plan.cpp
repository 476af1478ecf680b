// Problem solved: the §4.1 random variations of one pre-flight test, drawn from its seed in a
// fixed order (so that the same seed gives the same test bit for bit):
//   ambient ~ U[-40, 40] C (drawn even when overridden, so later draws do not shift);
//   step-load instant ~ U[0, duration) rounded to the outer-loop grid, amplitude ~ N(0, 0.2 F_A,max);
//   per actuator: each friction coefficient x (1 + 0.4 z), redrawn while not positive (the only
//   truncation, P = 0.6 %), each motor parameter (R, L_s, M, Lambda) x (1 + 0.01 z).

#include "phm/plant_sim/test_plan.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace phm::plant {
namespace {

class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double normal() {
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  double positive_factor(double sigma) {
    for (;;) {
      const double f = 1.0 + sigma * normal();
      if (f > 0.0) return f;
    }
  }
  std::uint64_t raw() { return rng_(); }

 private:
  std::mt19937_64 rng_;
};

void vary_actuator(PlantParams& p, Draws& d) {
  // Friction law coefficients and their temperature dependence (sigma 40 %).
  for (double* c : {&p.gearbox.static_friction_nm, &p.gearbox.dynamic_friction_nm, &p.gearbox.stribeck_scale,
                    &p.gearbox.quadratic_friction_nm_s2, &p.gearbox.friction_temp_coeff_per_k,
                    &p.gearbox.efficiency_temp_coeff_per_k, &p.screw.static_friction_nm, &p.screw.dynamic_friction_nm,
                    &p.screw.stribeck_scale, &p.screw.viscous_friction_nms, &p.screw.friction_temp_coeff_per_k})
    *c *= d.positive_factor(kFrictionSigmaRel);
  // Eq. 9/12 require T_S >= T_D: keep the drawn values, order them.
  if (p.gearbox.dynamic_friction_nm > p.gearbox.static_friction_nm)
    std::swap(p.gearbox.dynamic_friction_nm, p.gearbox.static_friction_nm);
  if (p.screw.dynamic_friction_nm > p.screw.static_friction_nm)
    std::swap(p.screw.dynamic_friction_nm, p.screw.static_friction_nm);
  // Motor parameters (sigma 1 %).
  for (double* c : {&p.motor.phase_resistance_ohm, &p.motor.self_inductance_h, &p.motor.mutual_inductance_h,
                    &p.motor.pm_flux_linkage_wb})
    *c *= d.positive_factor(kMotorSigmaRel);
}

}  // namespace

double macro_step_s(const PlantParams& p) { return 1.0 / p.control.outer_loop_rate_hz; }

std::uint64_t macro_steps_per_test(const PlantParams& p) {
  return static_cast<std::uint64_t>(std::llround(p.test.duration_s * p.control.outer_loop_rate_hz));
}

PairTestPlan make_pair_test_plan(const PlantParams& params, const HealthState& monitored, const HealthState& opposing,
                                 const TestOptions& options) {
  validate_params(params);
  Draws d(options.seed);
  PairTestPlan plan;
  const double ambient = kAmbientMinC + (kAmbientMaxC - kAmbientMinC) * d.uniform();
  plan.ambient_temp_c = std::isnan(options.ambient_temp_c) ? ambient : options.ambient_temp_c;
  const double h = macro_step_s(params);
  const double t_load = params.test.duration_s * d.uniform();
  plan.load.time_s = std::round(t_load / h) * h;
  plan.load.force_n = kLoadSigmaRelOfMax * params.surface.max_aero_load_n * d.normal();
  for (int a = 0; a < 2; ++a) {
    ActuatorTestSpec& s = plan.spec[a];
    s.nominal = params;
    s.actual = params;
    vary_actuator(s.actual, d);
    s.health = a == 0 ? monitored : opposing;
    s.role = a == 0 ? ActuatorRole::kMonitored : ActuatorRole::kOpposing;
    s.inverter = options.inverter;
    s.fault_model = options.fault_model;
    s.voltage_sensors = options.voltage_sensors;
    s.ambient_temp_c = plan.ambient_temp_c;
    s.initial_winding_temp_c = std::isnan(options.initial_winding_temp_c) ? plan.ambient_temp_c
                                                                          : options.initial_winding_temp_c;
    s.load = plan.load;
    s.solver = options.solver;
    s.noise_method = options.noise;
    s.record_true_waveforms = options.record_true_waveforms;
  }
  for (int a = 0; a < 2; ++a) plan.spec[a].noise_seed = d.raw();
  return plan;
}

void apply_plant_path(PlantPath path, TestOptions& options) {
  options.solver.averaged = path == PlantPath::kReference ? AveragedIntegrator::kAuto
                                                          : AveragedIntegrator::kExponentialRk;
  options.noise = path == PlantPath::kFast ? NormalMethod::kZiggurat : NormalMethod::kBoxMuller;
}

PlantPath parse_plant_path(const std::string& name) {
  if (name == "reference") return PlantPath::kReference;
  if (name == "fast") return PlantPath::kFast;
  if (name == "fast-reference-noise") return PlantPath::kFastReferenceNoise;
  throw std::invalid_argument("plant path must be 'reference', 'fast' or 'fast-reference-noise', not '" + name + "'");
}

const char* plant_path_name(PlantPath path) {
  switch (path) {
    case PlantPath::kFast: return "fast";
    case PlantPath::kFastReferenceNoise: return "fast-reference-noise";
    default: return "reference";
  }
}

}  // namespace phm::plant
