// detector_factory.cpp: kind dispatch for construction and restoration.
#include "phm/anomaly/detector_factory.hpp"

#include <nlohmann/json.hpp>

#include "phm/anomaly/data_driven_detector.hpp"
#include "phm/anomaly/particle_filter_detector.hpp"

namespace phm::anomaly {

namespace {
using R = Result<std::unique_ptr<Detector>>;

template <class D>
R wrap(Result<D> r) {
  if (!r) return R::failure(std::move(r.error));
  return R::success(std::make_unique<D>(std::move(*r.value)));
}
}  // namespace

R make_detector(const DetectorConfig& config) {
  if (config.kind == DetectorKind::kDataDriven) return wrap(DataDrivenDetector::create(config));
  return wrap(ParticleFilterDetector::create(config));
}

R deserialize_detector(const std::string& json) {
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains("kind") || !j["kind"].is_string()) {
    return R::failure("detector state has no kind");
  }
  const auto kind = parse_detector_kind(j["kind"].get<std::string>());
  if (!kind) return R::failure("detector state has an unknown kind");
  if (*kind == DetectorKind::kDataDriven) return wrap(DataDrivenDetector::deserialize(json));
  return wrap(ParticleFilterDetector::deserialize(json));
}

}  // namespace phm::anomaly
