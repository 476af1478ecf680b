// prognostics_config.cpp: see prognostics_config.hpp.
#include "phm/prognostics/prognostics_config.hpp"

#include "phm/feature/features.hpp"

#include <cmath>
#include <limits>
#include <optional>

namespace phm::prognostics {

void PrognosticsConfig::declare(service::Parameters& p) {
  p.add("feature", feature, "the feature the prognosis runs on").check(feature::check_feature_name, "a feature name");
  p.add("model", model_key_, "the degradation model: Eq. 24 in flight hours, or Eq. 7 in thermal exposure")
      .choices({"paper", "exposure"});
  p.add("threshold", threshold_, "failure threshold on the feature").default_text("per feature");
  p.add("history_size", history_size, "features before detection a start runs over (0: every feature)");
  p.add("history_threads", history_threads, "threads of a start's pass over the history").range(1u, 2u);
  p.add("history_table", history_table, "the two-thread start's variates made at start-up");
  processing.declare_store(p);
  processing.declare_inputs(p);
  p.add_object(
      "prognoser",
      [this](const nlohmann::json& j) -> std::string {
        util::Result<PrognoserConfig> r = parse_prognoser_config(j);
        if (!r) return r.error;
        prognoser = *r;
        hazard_zone_given_ = j.contains("hazard_lower") || j.contains("hazard_upper");
        return "";
      },
      "the particle filter and its fit (section \"The prognoser's keys\")",
      service::keys_of(prognoser_config_to_json(PrognoserConfig{}), {"failure_threshold"}));
  p.add_object(
      "exposure",
      [this](const nlohmann::json& j) -> std::string {
        util::Result<ExposureConfig> r = parse_exposure_config(j);
        if (!r) return r.error;
        exposure = *r;
        return "";
      },
      "the exposure model's settings (section \"The exposure model\")",
      service::keys_of(exposure_config_to_json(ExposureConfig{}), {"climate_file"}));
}

void PrognosticsConfig::finish(const service::Parameters& p) {
  if (p.given("threshold")) {
    prognoser.with_threshold(threshold_);
  } else if (!hazard_zone_given_) {
    const feature::FeatureInfo* f = feature::feature_info(feature);
    if (f == nullptr || std::isnan(f->failure_threshold)) {
      throw service::ConfigError("no default threshold for feature '" + feature + "': set 'threshold'");
    }
    prognoser.with_threshold(f->failure_threshold);
  }
  if (auto err = prognoser.validate()) throw service::ConfigError("prognoser: " + *err);
  if (history_size != 0 && history_size < prognoser.min_fit_points) {
    throw service::ConfigError("history_size must be 0 (every feature) or at least prognoser.min_fit_points");
  }
  model = model_key_ == "exposure" ? ModelKind::kExposure : ModelKind::kPaper;
  if (model == ModelKind::kExposure) {
    if (prognoser.health_map.empty() || prognoser.scale != FeatureScale::kLog) {
      throw service::ConfigError(
          "model: \"exposure\" needs prognoser.health_map (feature to W_f) and feature_scale \"log\"");
    }
    if (history_size != 0 && history_size < exposure.min_fit_points) {
      throw service::ConfigError("history_size must be 0 (every feature) or at least exposure.min_fit_points");
    }
    future = std::make_shared<const FutureExposure>(exposure);
  }
}

}  // namespace phm::prognostics
