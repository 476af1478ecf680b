// Prognoser of paper §6: per actuator, the Eq. 24 degradation model tuned over a moving window, the SIR
// particle filter (Eq. 20–22) that tracks the feature with it, and the long-term prediction to the failure
// threshold (Eq. 23, Eq. 25). Pure computation: no DDS, no database, no logging; the service publishes
// and persists what this class returns.
//
// Order of one observe(t_k, y_k) (paper Fig. 8):
//   1. reject a bad sample (non-finite, time not strictly increasing) — nothing of the state changes;
//   2. filter prediction with the model tuned on the data up to t_{k−1} (Eq. 20), weight update with y_k
//      (Eq. 22), resampling on low ESS;
//   3. y_k enters the window and the model is re-tuned (for the next step and for predict()).
// The filter starts (particles drawn around the fitted value) when the window first holds min_fit_points
// samples. initialize(history) is exactly a reset() followed by observe() of every history sample.
//
// Persistence: serialize() writes the FULL state (configuration, origin, window, model parameters, noise
// scale, particles, weights, RNG state) as JSON with every double as a C99 hex-float string, so that
// deserialize() followed by the same observe() calls reproduces the same outputs bit for bit.
#pragma once

#include "phm/prognostics/degradation_model.hpp"
#include "phm/prognostics/particle_filter.hpp"
#include "phm/prognostics/predictor.hpp"
#include "phm/prognostics/prognoser_config.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace phm::prognostics {

namespace detail {
class VariateTable;  // variate_stream.hpp (internal)
}  // namespace detail

enum class RejectReason {
  kNone,
  kNonFiniteTime,
  kNonFiniteFeature,
  kTimeWentBackwards,
  kRepeatedTime,
  kTimeOutOfRange,  // |flight_hours| > kMaxFlightHours: not a plausible operating time
  kBadExposure,     // ExposurePrognoser: exposure not finite, negative or decreasing
};
[[nodiscard]] std::string_view to_string(RejectReason reason) noexcept;

struct FeatureSample {
  double flight_hours = 0.0;
  double feature = 0.0;
};

// Result of observe(): whether the sample was used and, if the filter runs, its state after the sample.
struct StepResult {
  bool accepted = false;
  RejectReason reason = RejectReason::kNone;
  bool filter_active = false;          // the filter has started (window reached min_fit_points)
  double feature_estimate = 0.0;       // weighted mean of the particle levels (0 before start)
  double effective_sample_size = 0.0;  // after the weight update (0 before start)
  bool resampled = false;
};

// Result of initialize(history).
struct HistoryResult {
  std::size_t accepted = 0;
  std::size_t rejected = 0;
};

enum class RulStatus {
  kOk,
  kTooFewPoints,     // the filter has not started yet
  kHorizonExceeded,  // fewer than 95 % of the particles fail within prediction_horizon_h
};
[[nodiscard]] std::string_view to_string(RulStatus status) noexcept;

struct RulEstimate {
  bool valid = false;  // status == kOk
  RulStatus status = RulStatus::kTooFewPoints;
  double prediction_time_h = 0.0;  // t_p, the time of the last accepted sample
  // Eq. 25, hours of operation from t_p: 5 %, 50 % and 95 % points of the failure-time distribution of the
  // weighted particles. Unreached percentiles equal prediction_horizon_h (and valid is false).
  double rul_p05_h = 0.0;
  double rul_p50_h = 0.0;
  double rul_p95_h = 0.0;
  double eol_p50_h = 0.0;  // t_p + rul_p50_h
  // Eq. 24 in hours since origin_h: f(t) = a + b (t − t0)² + c e^{d (t − t0)}, in the model's scale
  // (config.scale: the feature itself, or its natural log).
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  double d = 0.0;
  double origin_h = 0.0;
  double threshold = 0.0;  // H_up (= H_lb for a hard threshold), feature units
  double hazard_lower = 0.0;
  double feature_estimate = 0.0;         // weighted mean particle level at t_p, back in feature units
  double noise_std = 0.0;                // σ_y, robust scale 1.4826·median|residual| of the window fit (model scale)
  double failure_probability_now = 0.0;  // Eq. 23 at t_p
  // The exposure model (ExposurePrognoser) only; NaN for the paper's model.
  double exposure_h = std::numeric_limits<double>::quiet_NaN();           // the actuator's exposure at t_p
  double log_fault_ratio = std::numeric_limits<double>::quiet_NaN();      // posterior mean of ln W_f
  double rate_per_exposure_h = std::numeric_limits<double>::quiet_NaN();  // posterior mean growth rate
};

class Prognoser {
 public:
  // Precondition: config.validate() is empty (asserted; the service validates at start-up).
  explicit Prognoser(const PrognoserConfig& config);

  // Forgets all data; the next sample becomes the origin of the time axis.
  void reset();
  // reset() and observe() of every sample of the history (the feature series before detection).
  // threads >= 2: the same result, bit for bit, from two threads: a helper runs the validation, window and
  // model tuning of every sample and produces the filter's random variates ahead (variate_stream.hpp),
  // while the calling thread runs the filter cycles; either thread does the other's work when it finds
  // none done, so a helper that gets no processor costs time, not correctness. With either number of
  // threads, when prepare_history_start() has made this seed's variates the filter reads them (the same
  // result again).
  HistoryResult initialize(std::span<const FeatureSample> history, unsigned threads = 1);
  // Makes, once per process and filter seed, the filter's variates that initialize(history) reads for a
  // history of up to history_size samples (a VariateTable, variate_stream.hpp; about 90 kB per 2048 engine
  // words: 6 MB for 200 samples of 500 particles), so that a start does no variate work; it reads past the
  // end of them as without them. Thread-safe; the same results with or without.
  static void prepare_history_start(const PrognoserConfig& config, std::size_t history_size);
  // The 2048-word chunks prepare_history_start() makes.
  [[nodiscard]] static std::size_t history_start_chunks(const PrognoserConfig& config, std::size_t history_size);
  StepResult observe(double flight_hours, double feature);

  [[nodiscard]] RulEstimate predict() const;
  [[nodiscard]] StateEstimate estimate() const { return filter_.estimate(); }

  // Exact persistence: kFormat, JSON with the arrays as base64 of their binary64 bytes; kFormatV1 (the
  // arrays as hex-float strings) is read too.
  [[nodiscard]] std::string serialize() const;
  [[nodiscard]] nlohmann::json to_json() const;
  // The reason, on malformed text, unknown format version or inconsistent state.
  [[nodiscard]] static util::Result<Prognoser> deserialize(const std::string& text);
  [[nodiscard]] static util::Result<Prognoser> from_json(const nlohmann::json& j);

  [[nodiscard]] const PrognoserConfig& config() const noexcept { return config_; }
  [[nodiscard]] const DegradationModel& model() const noexcept { return model_; }
  [[nodiscard]] const ParticleFilter& filter() const noexcept { return filter_; }
  [[nodiscard]] bool filter_active() const noexcept { return started_; }
  [[nodiscard]] std::size_t window_count() const noexcept { return window_count_; }
  [[nodiscard]] std::size_t accepted_count() const noexcept { return accepted_count_; }

  static constexpr std::string_view kFormat = "phm.prognostics.prognoser/2";
  static constexpr std::string_view kFormatV1 = "phm.prognostics.prognoser/1";
  static constexpr double kMaxFlightHours = 1e7;  // ~1100 years; keeps τ² and e^{Dτ} finite

 private:
  // What one accepted sample asks of the filter: kInitialize (level, level_std) or kStep (increment, dt_h,
  // y, noise_std), as advance_model() computes it.
  struct FilterCall {
    enum class Kind : std::uint8_t { kNone, kInitialize, kStep };
    Kind kind = Kind::kNone;
    double p0 = 0.0;
    double p1 = 0.0;
    double p2 = 0.0;
    double p3 = 0.0;
  };
  // observe() without the filter: validation, window, model tuning (Eq. 24); the filter's part in `call`.
  StepResult advance_model(double flight_hours, double feature, FilterCall& call);
  // initialize() with the filter's variates from a VariateStream (`table`'s first, when there is one):
  // with the process's helper thread when `helper`, else on the caller alone.
  HistoryResult initialize_from_stream(std::span<const FeatureSample> history, bool helper,
                                       std::shared_ptr<const detail::VariateTable> table);
  // The table prepare_history_start() made for this seed, or null.
  [[nodiscard]] static std::shared_ptr<const detail::VariateTable> history_table(const PrognoserConfig& config);
  void push_window(double t_h, double y);
  void refit();

  PrognoserConfig config_;
  ModelFitter fitter_;
  ParticleFilter filter_;
  Predictor predictor_;
  DegradationModel model_;

  bool has_origin_ = false;
  double origin_h_ = 0.0;
  double last_t_h_ = 0.0;
  Eigen::ArrayXd window_t_h_;  // oldest first, window_count_ valid entries
  Eigen::ArrayXd window_y_;
  std::size_t window_count_ = 0;
  Eigen::ArrayXd tau_scratch_;
  Eigen::ArrayXd resid_scratch_;
  bool started_ = false;
  double noise_std_ = 0.0;     // robust scale σ_y of the residuals (filter likelihood)
  double residual_rms_ = 0.0;  // √(SSR/(n−4)) (parameter posterior of the prediction)
  double fit_ssr_ = 0.0;
  std::size_t fits_done_ = 0;
  std::size_t accepted_count_ = 0;
};

}  // namespace phm::prognostics
