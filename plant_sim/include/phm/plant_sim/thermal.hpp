// Winding temperature over a flight segment by Eq. 4, for the mission simulator (issue 4):
// the mean winding temperature of each segment feeds the degradation law Eq. 7.
#pragma once

#include "phm/plant_sim/params.hpp"

namespace phm::plant {

struct SegmentThermalResult {
  double mean_winding_temp_c = 0.0;   // time average over the segment
  double final_winding_temp_c = 0.0;  // initial value of the next segment
  double copper_loss_w = 0.0;         // at the mean temperature
};

// Eq. 4 with R(T) = R_20 (1 + alpha (T - T_ref)) and three phases carrying mean_phase_current_rms_a:
//   C dtheta/dt = 3 I^2 R(T_amb + theta) - H theta,
// linear in theta, solved in closed form (theta_inf = P0 / (H - a), tau = C / (H - a),
// a = 3 I^2 R_20 alpha). Throws std::invalid_argument for thermal runaway (a >= H) or bad inputs.
SegmentThermalResult segment_winding_temperature(const PlantParams& params, double duration_s, double ambient_c,
                                                 double mean_phase_current_rms_a, double initial_winding_temp_c);

// Phase RMS current needed to hold a mean rod force (N) against the surface, at low speed:
// I_rms = |F| / (ratio eta_gb eta_rs K_t sqrt 2) (motoring).
double phase_current_rms_for_force(const PlantParams& params, double mean_rod_force_n);

}  // namespace phm::plant
