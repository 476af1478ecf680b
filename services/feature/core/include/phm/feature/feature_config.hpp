// feature_config.hpp: phm-feature's configuration, without DDS: the service (services/feature/feature_node.cpp)
// and phm-eval read it through the same declarations.
#pragma once

#include "phm/common/parameters.hpp"
#include "phm/common/processing_options.hpp"
#include "phm/feature/features.hpp"
#include "phm/feature/window.hpp"

#include <cstddef>
#include <cstdint>

namespace phm::feature {

struct FeatureConfig {
  ValidationLimits limits;
  FeatureOptions options;
  service::ProcessingOptions processing;  // state_dir and max_uncommitted (the rest is in limits)
  // Resource limit of the window reader (max_samples): how many received windows wait in it at most.
  // A reliable reader whose history is full refuses the next window without acknowledging it, so the
  // writer keeps it and retransmits it later (back-pressure, nothing lost); 0: unlimited.
  int32_t max_queued_windows = 64;
  std::size_t workers = 0;  // threads computing features, the loop's included; 0: one per CPU (at most 8)
  std::size_t batch = 32;   // windows taken per loop wake-up

  // Its keys (docs/services/feature.md, "Configuration keys"); the rules between them are checks of the keys.
  void declare(service::Parameters& p);
  void finish(const service::Parameters&) {}
};

}  // namespace phm::feature
