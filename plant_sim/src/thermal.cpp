// Problem solved: Eq. 4 over one flight segment with constant mean phase current I and ambient
// T_a, with R linear in temperature:
//   C dtheta/dt = P0 + a theta - H theta,  P0 = 3 I^2 R_20 (1 + alpha (T_a - T_ref)),
//   a = 3 I^2 R_20 alpha.
// Closed form: theta(t) = theta_inf + (theta_0 - theta_inf) exp(-t / tau), tau = C / (H - a),
// theta_inf = P0 / (H - a); the segment mean is theta_inf + (theta_0 - theta_inf) tau/D (1 - e^{-D/tau}).

#include "phm/plant_sim/thermal.hpp"

#include <cmath>
#include <stdexcept>

namespace phm::plant {

SegmentThermalResult segment_winding_temperature(const PlantParams& p, double duration_s, double ambient_c,
                                                 double current_rms_a, double initial_winding_temp_c) {
  if (!(duration_s >= 0.0) || !std::isfinite(ambient_c) || !std::isfinite(current_rms_a) ||
      !std::isfinite(initial_winding_temp_c))
    throw std::invalid_argument("segment_winding_temperature: duration must be >= 0 and inputs finite");
  const double r20 = p.motor.phase_resistance_ohm;
  const double alpha = p.motor.resistance_temp_coeff_per_k;
  const double i2 = current_rms_a * current_rms_a;
  const double p0 = 3.0 * i2 * r20 * (1.0 + alpha * (ambient_c - p.motor.reference_temp_c));
  const double a = 3.0 * i2 * r20 * alpha;
  const double h_eff = p.thermal.conductance_w_per_k - a;
  if (h_eff <= 0.0) throw std::invalid_argument("segment_winding_temperature: thermal runaway (I too high)");
  const double tau = p.thermal.capacitance_j_per_k / h_eff;
  const double th_inf = p0 / h_eff;
  const double th0 = initial_winding_temp_c - ambient_c;
  SegmentThermalResult r;
  const double decay = std::exp(-duration_s / tau);
  r.final_winding_temp_c = ambient_c + th_inf + (th0 - th_inf) * decay;
  const double mean_th = duration_s > 0.0 ? th_inf + (th0 - th_inf) * tau / duration_s * (1.0 - decay) : th0;
  r.mean_winding_temp_c = ambient_c + mean_th;
  r.copper_loss_w = 3.0 * i2 * r20 * (1.0 + alpha * (r.mean_winding_temp_c - p.motor.reference_temp_c));
  return r;
}

double phase_current_rms_for_force(const PlantParams& p, double force_n) {
  const double ratio = transmission_ratio_rad_per_m(p);
  const double torque = std::abs(force_n) / (ratio * p.gearbox.efficiency * p.screw.efficiency);
  return torque / torque_constant_nm_per_a(p) / std::sqrt(2.0);
}

}  // namespace phm::plant
