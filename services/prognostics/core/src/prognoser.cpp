// Prognoser: window + model tuning + SIR filter + long-term prediction, and exact persistence of it all.
#include "phm/prognostics/prognoser.hpp"

#include "f64_base64.hpp"
#include "hex_float.hpp"
#include "phm/prognostics/random.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace phm::prognostics {

namespace {

using detail::hex;
using detail::unhex;

// Format /2: arrays as base64 of their binary64 bytes (f64_base64.hpp). Format /1 wrote them as JSON
// arrays of hex-float strings; both are read.
std::string encode_array(const Eigen::ArrayXd& a, Eigen::Index n) {
  return detail::encode_f64(a.data(), static_cast<std::size_t>(n));
}

Eigen::ArrayXd decode_array(const nlohmann::json& j) {
  if (j.is_string()) {
    const std::optional<std::vector<double>> v = detail::decode_f64(j.get_ref<const std::string&>());
    if (!v) throw std::invalid_argument("bad base64 array");
    return Eigen::Map<const Eigen::ArrayXd>(v->data(), static_cast<Eigen::Index>(v->size()));
  }
  if (!j.is_array()) throw std::invalid_argument("expected an array");
  Eigen::ArrayXd out(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) out(static_cast<Eigen::Index>(i)) = unhex(j[i]);
  return out;
}

}  // namespace

std::string_view to_string(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::kNone: return "none";
    case RejectReason::kNonFiniteTime: return "non-finite time";
    case RejectReason::kNonFiniteFeature: return "non-finite feature";
    case RejectReason::kTimeWentBackwards: return "time went backwards";
    case RejectReason::kRepeatedTime: return "repeated time";
    case RejectReason::kTimeOutOfRange: return "time out of range";
    case RejectReason::kBadExposure: return "bad exposure";
  }
  return "unknown";
}

std::string_view to_string(RulStatus status) noexcept {
  switch (status) {
    case RulStatus::kOk: return "ok";
    case RulStatus::kTooFewPoints: return "too few points";
    case RulStatus::kHorizonExceeded: return "horizon exceeded";
  }
  return "unknown";
}

Prognoser::Prognoser(const PrognoserConfig& config)
    : config_(config),
      fitter_(config.fit, std::max<std::size_t>(config.window_size, 5)),
      filter_(config.filter),
      predictor_(config.prediction, config.model_hazard()),
      window_t_h_(static_cast<Eigen::Index>(config.window_size)),
      window_y_(static_cast<Eigen::Index>(config.window_size)),
      tau_scratch_(static_cast<Eigen::Index>(config.window_size)),
      resid_scratch_(static_cast<Eigen::Index>(config.window_size)) {
  assert(!config.validate().has_value());
}

void Prognoser::reset() { *this = Prognoser(config_); }

HistoryResult Prognoser::initialize(std::span<const FeatureSample> history, unsigned threads) {
  std::shared_ptr<const detail::VariateTable> table = history_table(config_);
  if (threads >= 2 || table != nullptr) return initialize_from_stream(history, threads >= 2, std::move(table));
  reset();
  HistoryResult out;
  for (const FeatureSample& s : history) {
    if (observe(s.flight_hours, s.feature).accepted) {
      ++out.accepted;
    } else {
      ++out.rejected;
    }
  }
  return out;
}

StepResult Prognoser::observe(double flight_hours, double feature) {
  FilterCall call;
  StepResult out = advance_model(flight_hours, feature, call);
  if (!out.accepted) return out;
  if (call.kind == FilterCall::Kind::kStep) {
    const FilterStepStats stats = filter_.step(call.p0, call.p1, call.p2, call.p3);
    out.effective_sample_size = stats.effective_sample_size;
    out.resampled = stats.resampled;
  } else if (call.kind == FilterCall::Kind::kInitialize) {
    filter_.initialize(call.p0, call.p1);
    out.effective_sample_size = static_cast<double>(config_.filter.particle_count);
  }
  out.filter_active = started_;
  if (started_) out.feature_estimate = config_.from_model(filter_.level_mean());
  return out;
}

StepResult Prognoser::advance_model(double flight_hours, double feature, FilterCall& call) {
  StepResult out;
  call = FilterCall{};
  // 1. Validation: a rejected sample never touches the state.
  if (!std::isfinite(flight_hours)) {
    out.reason = RejectReason::kNonFiniteTime;
  } else if (std::abs(flight_hours) > kMaxFlightHours) {
    out.reason = RejectReason::kTimeOutOfRange;
  } else if (!std::isfinite(feature)) {
    out.reason = RejectReason::kNonFiniteFeature;
  } else if (window_count_ > 0 && flight_hours < last_t_h_) {
    out.reason = RejectReason::kTimeWentBackwards;
  } else if (window_count_ > 0 && flight_hours == last_t_h_ && config_.repeated_time == RepeatedTimePolicy::kReject) {
    out.reason = RejectReason::kRepeatedTime;
  }
  if (out.reason != RejectReason::kNone) {
    out.filter_active = started_;
    return out;
  }
  out.accepted = true;
  feature = config_.to_model(feature);  // from here on in the model's scale (identity for kLinear)
  if (!has_origin_) {
    has_origin_ = true;
    origin_h_ = flight_hours;
  }

  // 2. Filter cycle with the model tuned up to t_{k−1} (Eq. 20–22).
  if (started_) {
    const double increment = model_.value_at_h(flight_hours) - model_.value_at_h(last_t_h_);
    call = FilterCall{FilterCall::Kind::kStep, increment, flight_hours - last_t_h_, feature, noise_std_};
  }

  // 3. Window and model tuning (Eq. 24).
  push_window(flight_hours, feature);
  last_t_h_ = flight_hours;
  ++accepted_count_;
  if (window_count_ >= config_.min_fit_points) {
    refit();
    if (!started_) {
      call = FilterCall{FilterCall::Kind::kInitialize, model_.value_at_h(flight_hours), noise_std_, 0.0, 0.0};
      started_ = true;
    }
  }
  return out;
}

void Prognoser::push_window(double t_h, double y) {
  const Eigen::Index cap = window_t_h_.size();
  if (static_cast<Eigen::Index>(window_count_) < cap) {
    window_t_h_(static_cast<Eigen::Index>(window_count_)) = t_h;
    window_y_(static_cast<Eigen::Index>(window_count_)) = y;
    ++window_count_;
    return;
  }
  std::copy(window_t_h_.data() + 1, window_t_h_.data() + cap, window_t_h_.data());
  std::copy(window_y_.data() + 1, window_y_.data() + cap, window_y_.data());
  window_t_h_(cap - 1) = t_h;
  window_y_(cap - 1) = y;
}

void Prognoser::refit() {
  const Eigen::Index n = static_cast<Eigen::Index>(window_count_);
  const double inv_scale = 1.0 / config_.fit.time_scale_h;
  tau_scratch_.head(n) = (window_t_h_.head(n) - origin_h_) * inv_scale;
  const int every = config_.fit.grid_search_every;
  const bool run_grid = fits_done_ == 0 || (every > 0 && fits_done_ % static_cast<std::size_t>(every) == 0);
  const FitResult fit = fitter_.fit(tau_scratch_.data(), window_y_.data(), window_count_, model_.parameters().d,
                                    run_grid);
  model_ = DegradationModel(fit.params, origin_h_, config_.fit.time_scale_h);
  fit_ssr_ = fit.ssr;
  // σ_y: robust scale of the residuals, 1.4826·median|r| (consistent for Gaussian noise; one outlier does
  // not inflate it for a whole window), floored.
  const ModelParameters& m = fit.params;
  Eigen::ArrayXd::SegmentReturnType r = resid_scratch_.head(n);
  r = (window_y_.head(n) - m.a - m.b * tau_scratch_.head(n).square() -
       m.c_ref * ((tau_scratch_.head(n) - m.tau_ref) * m.d).exp())
          .abs();  // Eq. 24 residuals, vectorised (the exponent is ≤ 0 inside the window)
  const Eigen::Index mid = n / 2;
  std::nth_element(r.data(), r.data() + mid, r.data() + n);
  double med = r(mid);
  if (n % 2 == 0) med = 0.5 * (med + *std::max_element(r.data(), r.data() + mid));
  noise_std_ = std::max(config_.min_noise_std, 1.4826 * med);
  // The prediction's parameter posterior uses the plain residual RMS (the Gaussian quasi-likelihood of the
  // least-squares fit): an outlier widens the predicted intervals instead of narrowing them.
  residual_rms_ = std::max(config_.min_noise_std, std::sqrt(fit.ssr / static_cast<double>(window_count_ - 4)));
  ++fits_done_;
}

RulEstimate Prognoser::predict() const {
  RulEstimate out;
  out.threshold = config_.hazard.upper;
  out.hazard_lower = config_.hazard.lower;
  out.prediction_time_h = last_t_h_;
  out.origin_h = origin_h_;
  if (!started_) {
    out.status = RulStatus::kTooFewPoints;
    return out;
  }
  out.a = model_.a();
  out.b = model_.b_per_h2();
  out.c = model_.c();
  out.d = model_.d_per_h();
  out.noise_std = noise_std_;
  out.feature_estimate = config_.from_model(filter_.level_mean());
  // Per-particle growth curves over the current window (parameter and model-form uncertainty, see
  // predictor.hpp), drawn with a generator derived from (seed, accepted samples): predict() stays const.
  const Eigen::Index n = static_cast<Eigen::Index>(window_count_);
  ModelFitter fitter(config_.fit, window_count_);
  const Eigen::ArrayXd tau = (window_t_h_.head(n) - origin_h_) / config_.fit.time_scale_h;
  const CurveSamples curves = fitter.sample_curves(tau.data(), window_y_.data(), window_count_, residual_rms_,
                                                   model_.parameters().d, origin_h_, filter_.level().size(),
                                                   splitmix64(config_.filter.seed ^ splitmix64(accepted_count_)));
  const Prediction p = predictor_.predict(curves, last_t_h_, filter_.level(), filter_.rate(), filter_.weight());
  out.failure_probability_now = p.failure_probability_now;
  out.rul_p05_h = p.rul_h.p05;
  out.rul_p50_h = p.rul_h.p50;
  out.rul_p95_h = p.rul_h.p95;
  out.eol_p50_h = last_t_h_ + p.rul_h.p50;
  out.status = p.status == PredictionStatus::kOk ? RulStatus::kOk : RulStatus::kHorizonExceeded;
  out.valid = out.status == RulStatus::kOk;
  return out;
}

std::string Prognoser::serialize() const { return to_json().dump(); }

nlohmann::json Prognoser::to_json() const {
  const ModelParameters& m = model_.parameters();
  const Eigen::Index n = static_cast<Eigen::Index>(window_count_);
  nlohmann::json j{
      {"format", kFormat},
      {"config", prognoser_config_to_json(config_)},
      {"has_origin", has_origin_},
      {"origin_h", hex(origin_h_)},
      {"last_t_h", hex(last_t_h_)},
      {"window_t_h", encode_array(window_t_h_, n)},
      {"window_y", encode_array(window_y_, n)},
      {"started", started_},
      {"model",
       {{"a", hex(m.a)}, {"b", hex(m.b)}, {"c_ref", hex(m.c_ref)}, {"d", hex(m.d)}, {"tau_ref", hex(m.tau_ref)}}},
      {"noise_std", hex(noise_std_)},
      {"residual_rms", hex(residual_rms_)},
      {"fit_ssr", hex(fit_ssr_)},
      {"fits_done", fits_done_},
      {"accepted_count", accepted_count_},
      {"particles",
       {{"level", encode_array(filter_.level(), filter_.level().size())},
        {"rate", encode_array(filter_.rate(), filter_.rate().size())},
        {"weight", encode_array(filter_.weight(), filter_.weight().size())},
        {"rng", filter_.rng_state()}}},
  };
  return j;
}

util::Result<Prognoser> Prognoser::deserialize(const std::string& text) {
  try {
    return from_json(nlohmann::json::parse(text));
  } catch (const std::exception& e) {
    return util::Result<Prognoser>::failure(std::string("malformed state: ") + e.what());
  }
}

util::Result<Prognoser> Prognoser::from_json(const nlohmann::json& j) {
  const auto fail = [](const std::string& why) { return util::Result<Prognoser>::failure(why); };
  try {
    const std::string format = j.at("format").get<std::string>();
    if (format != kFormat && format != kFormatV1) return fail("unknown format " + j.at("format").dump());
    const util::Result<PrognoserConfig> cfg = parse_prognoser_config(j.at("config"));
    if (!cfg) return fail("config: " + cfg.error);
    Prognoser p(*cfg);
    p.has_origin_ = j.at("has_origin").get<bool>();
    p.origin_h_ = unhex(j.at("origin_h"));
    p.last_t_h_ = unhex(j.at("last_t_h"));
    const Eigen::ArrayXd wt = decode_array(j.at("window_t_h"));
    const Eigen::ArrayXd wy = decode_array(j.at("window_y"));
    if (wt.size() != wy.size() || wt.size() > p.window_t_h_.size()) return fail("window size mismatch");
    if (!wt.allFinite() || !wy.allFinite()) return fail("non-finite window");
    // Times increase; equal neighbours only where the policy takes a second measurement at a time.
    const bool equal_ok = p.config_.repeated_time == RepeatedTimePolicy::kMeasurementUpdate;
    for (Eigen::Index i = 1; i < wt.size(); ++i)
      if (!(wt(i) > wt(i - 1) || (equal_ok && wt(i) == wt(i - 1)))) return fail("window times not increasing");
    if (wt.size() > 0 && (wt(wt.size() - 1) != p.last_t_h_ || !p.has_origin_)) return fail("window/time mismatch");
    p.window_count_ = static_cast<std::size_t>(wt.size());
    p.window_t_h_.head(wt.size()) = wt;
    p.window_y_.head(wy.size()) = wy;
    p.started_ = j.at("started").get<bool>();
    if (p.started_ && p.window_count_ < p.config_.min_fit_points) return fail("started with too few points");
    const nlohmann::json& m = j.at("model");
    ModelParameters mp;
    mp.a = unhex(m.at("a"));
    mp.b = unhex(m.at("b"));
    mp.c_ref = unhex(m.at("c_ref"));
    mp.d = unhex(m.at("d"));
    mp.tau_ref = unhex(m.at("tau_ref"));
    if (!std::isfinite(mp.a) || !(mp.b >= 0.0) || !(mp.c_ref >= 0.0) || !(mp.d >= 0.0) || !std::isfinite(mp.b) ||
        !std::isfinite(mp.c_ref) || !std::isfinite(mp.d) || !std::isfinite(mp.tau_ref))
      return fail("model parameters out of bounds");
    p.model_ = DegradationModel(mp, p.origin_h_, p.config_.fit.time_scale_h);
    p.noise_std_ = unhex(j.at("noise_std"));
    p.residual_rms_ = unhex(j.at("residual_rms"));
    p.fit_ssr_ = unhex(j.at("fit_ssr"));
    if (p.started_ &&
        !(p.noise_std_ > 0.0 && std::isfinite(p.noise_std_) && p.residual_rms_ > 0.0 && std::isfinite(p.residual_rms_)))
      return fail("bad noise_std/residual_rms");
    p.fits_done_ = j.at("fits_done").get<std::size_t>();
    p.accepted_count_ = j.at("accepted_count").get<std::size_t>();
    const nlohmann::json& parts = j.at("particles");
    if (!p.filter_.restore(decode_array(parts.at("level")), decode_array(parts.at("rate")),
                           decode_array(parts.at("weight")), parts.at("rng").get<std::string>()))
      return fail("particles: size mismatch, invalid values or unreadable RNG state");
    return p;
  } catch (const std::exception& e) {
    return fail(std::string("malformed state: ") + e.what());
  }
}

}  // namespace phm::prognostics
