// detector_factory.hpp: builds the configured detector, or restores one from its serialised state.
#pragma once

#include <memory>
#include <string>

#include "phm/anomaly/detector.hpp"

namespace phm::anomaly {

// Validates config and builds the detector of config.kind.
Result<std::unique_ptr<Detector>> make_detector(const DetectorConfig& config);
// Restores a detector from Detector::serialize() output, dispatching on its "kind".
Result<std::unique_ptr<Detector>> deserialize_detector(const std::string& json);

}  // namespace phm::anomaly
