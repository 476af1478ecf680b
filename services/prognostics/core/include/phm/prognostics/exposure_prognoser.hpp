// ExposurePrognoser: the RUL of a turn-to-turn short driven by the thermal exposure of the missions flown,
// and predicted through missions still to come drawn from the operator's climatology.
//
// Eq. 7 grows the fault ratio at γ = β e^{α T_w}. With the exposure E = ∫ e^{α (T_w − T_ref)} dt of the
// flown segments (plant_sim/exposure.hpp: Eq. 4 with the actuator's nominal thermal parameters, α a
// configured nominal value), ln W_f = ln W_f,0 + r·E with r = β e^{α T_ref}: a straight line in exposure,
// whatever the weather. The prognoser observes y = ln Ŵ_f(feature) (the health map of PrognoserConfig)
// at the exposure of each check and tracks z = ln W_f and r with a particle filter whose state evolves
// with exposure, not with flight hours:
//
//     z_i ← z_i + r_i·ΔE + σ_z·√ΔE·ξ,      r_i ← r_i·exp(σ_r·√ΔE·η),       ξ, η ~ N(0, 1)
//     y = z + σ_y·ν,  ν Student-t (ν = student_t_dof),  σ_y: robust residual scale of the window's line
//
// The detection limit. Below the health map's first knot (the lowest W_f of the plant grid it was made
// from) a feature is mostly the healthy actuator's noise: its ln Ŵ_f sits on a floor whatever the true
// W_f. Such an observation is censored: it says only "z + noise < y_c", with the likelihood
// Φ((y_c − z)/σ_y) (a Tobit model), instead of pulling the line down to the floor.
//
// The start. When the window holds min_fit_points samples (streaming) or at the detection (with the
// history), the filter's particles are drawn by adaptive importance sampling from the posterior of the
// window's line: a prior of z uniform on [ln 1e-5, ln W_f,EOL] and of r log-normal (rate_prior_median,
// rate_prior_log_sd: the fleet's prior, set on the tuning lives), times the window's likelihoods;
// three rounds, each proposing from a Gaussian fitted to the last. After each resampling a Liu–West
// kernel (kernel_discount δ: shrink a = (3δ − 1)/(2δ) toward the mean, jitter with (1 − a²) of the
// covariance, in (z, ln r)) keeps the cloud diverse without widening it: (z, r) is the line's two
// static parameters seen at the newest exposure.
//
// Prediction (Eq. 23, 25 in exposure): particle i needs ΔE_i = (ln W_f,EOL − z_i)/r_i more exposure. A
// `FutureExposure` holds K sampled futures of the operator's mission climatology (sequencer::MissionPlanner
// with the configured profile: by default the §5.1 distributions the sequencer flies), each a cumulative
// exposure against flight hours; particle i follows future (i + offset) mod K, offset drawn from (seed,
// samples accepted), and fails at the flight hour its future reaches ΔE_i. RUL_q are the weighted
// percentiles of those times, in flight hours: the band carries the state's uncertainty and the weather
// still to come.
#pragma once

#include "phm/plant_sim/exposure.hpp"
#include "phm/plant_sim/params.hpp"
#include "phm/prognostics/prognoser.hpp"
#include "phm/sequencer/mission.hpp"

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace phm::prognostics {

// How the flown exposure and the future missions are modelled (prognostics.json "exposure").
struct ExposureConfig {
  plant::ArrheniusLaw law{};                            // nominal α, T_ref, sub-segments
  plant::PlantParams params = plant::default_params();  // nominal thermal and load-current parameters
  double initial_winding_temp_c = 20.0;                 // Eq. 4 state before the first segment
  sequencer::MissionProfile climate{};                  // the future missions' distributions (§5.1)
  std::size_t future_paths = 128;                       // K sampled futures
  std::size_t future_missions = 1024;                   // missions per future (then its mean rate)
  std::uint64_t future_seed = 20170101;                 // seed of the futures (not the sequencer's)
  std::size_t window_size = 50;                         // samples of the noise scale's line fit
  std::size_t min_fit_points = 30;                      // samples before the filter starts
  double min_noise_std = 0.02;                          // floor of σ_y, ln W_f
  double level_noise_per_sqrt_exposure = 0.0;           // σ_z, ln W_f per √(exposure hour)
  double rate_noise_per_sqrt_exposure = 0.02;           // σ_r, log-rate per √(exposure hour)
  double default_noise_std = 0.2;                       // σ_y while the window has < 5 uncensored samples
  // y_c = ln of this fault ratio: observations below are censored. 0: the health map's first knot (none
  // without a map).
  double censor_below_fault_ratio = 0.0;
  double rate_prior_median = 0.04;           // r, ln W_f per exposure hour
  double rate_prior_log_sd = 1.0;            // spread of ln r
  std::size_t start_draws_per_particle = 8;  // importance draws per particle per round
  double kernel_discount = 0.99;             // Liu–West δ; 1: no kernel

  [[nodiscard]] std::optional<std::string> validate() const;  // the first invalid setting, with its key
};

// Parses the "exposure" object (missing keys keep their defaults; unknown keys, wrong types and bad values
// are errors naming the key, e.g. "exposure.climate.ground_min_c: ..."). `thermal` keys override the
// nominal plant parameters; `climate` keys the mission profile; `climate_file`, a JSON file of climate keys.
[[nodiscard]] util::Result<ExposureConfig> parse_exposure_config(const nlohmann::json& j);
[[nodiscard]] nlohmann::json exposure_config_to_json(const ExposureConfig& c);

// The first impossible segment of a test command, with the reason (negative or non-finite duration, a
// duration over 24 h, a non-finite or implausible ambient, a load outside [0, 1], the fraction of the nominal force); nullopt when all are
// possible. Nothing of a refused command enters the exposure.
[[nodiscard]] std::optional<std::string> check_segments(std::span<const plant::ReportedSegment> segments);

// K futures of the climatology: cumulative (flight hours, exposure) at every segment end. Built once by
// the owner (the service, the evaluation) and shared, read-only, by every prognoser of that configuration.
class FutureExposure {
 public:
  explicit FutureExposure(const ExposureConfig& config);
  [[nodiscard]] std::size_t paths() const noexcept { return hours_.size(); }
  // Flight hours after which future k has accumulated `exposure_h` (≥ 0).
  [[nodiscard]] double hours_to(std::size_t k, double exposure_h) const;
  [[nodiscard]] double mean_exposure_per_hour() const noexcept { return mean_rate_; }

 private:
  std::vector<std::vector<double>> hours_, exposure_;
  std::vector<double> tail_rate_;  // per future: exposure per hour over the whole future (beyond its end)
  double mean_rate_ = 0.0;
};

// What the exposure prognoser publishes beyond RulEstimate (the filter's state in exposure).
struct ExposureEstimate {
  double exposure_h = 0.0;           // E at the last accepted sample
  double log_fault_ratio = 0.0;      // posterior mean of z = ln W_f
  double rate_per_exposure_h = 0.0;  // posterior mean of r
};

class ExposurePrognoser {
 public:
  // `prognoser` gives the health map, the failure threshold (hazard.lower, feature units), the particle
  // count, Student-t ν, the ESS fraction, the seed, the repeated-time policy and the horizon; `future` the
  // futures (shared; must outlive this object's predictions; not serialised).
  ExposurePrognoser(const PrognoserConfig& prognoser, const ExposureConfig& exposure,
                    std::shared_ptr<const FutureExposure> future);

  // One check. may_start false: the sample joins the window but the filter does not start on it (a
  // history before its detection; start_if_ready() then starts on the whole window).
  StepResult observe(double flight_hours, double exposure_h, double feature, bool may_start = true);
  void start_if_ready();
  [[nodiscard]] double censor_log_fault_ratio() const noexcept { return log_censor_; }
  [[nodiscard]] RulEstimate predict() const;
  [[nodiscard]] ExposureEstimate exposure_estimate() const;
  [[nodiscard]] bool active() const noexcept { return active_; }

  [[nodiscard]] std::string serialize() const;
  [[nodiscard]] static util::Result<ExposurePrognoser> deserialize(const PrognoserConfig& prognoser,
                                                                   const ExposureConfig& exposure,
                                                                   std::shared_ptr<const FutureExposure> future,
                                                                   const std::string& text);
  static constexpr const char* kFormat = "phm.prognostics.exposure/1";

 private:
  void start();
  void step(double d_exposure, double y);
  void update_noise_scale();
  double normal();
  void normal_pair(double& a, double& b);  // both variates of one polar pair
  [[nodiscard]] double log_likelihood(double y, double z) const;
  void liu_west_kernel();

  PrognoserConfig pc_;
  ExposureConfig ec_;
  std::shared_ptr<const FutureExposure> future_;
  std::mt19937_64 rng_;
  std::deque<double> win_e_, win_y_;
  std::size_t accepted_ = 0;
  double last_t_ = 0.0, last_e_ = 0.0;
  bool has_last_ = false;
  bool active_ = false;
  double sigma_y_ = 0.0;
  double log_eol_ = 0.0;                                          // ln W_f at the threshold
  double log_censor_ = -std::numeric_limits<double>::infinity();  // y_c
  Eigen::ArrayXd z_, r_, w_;
};

}  // namespace phm::prognostics
