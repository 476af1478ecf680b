// prognostics_config.hpp: phm-prognostics's configuration, without DDS: the service
// (services/prognostics/prognostics_node.cpp) and phm-eval read it through the same declarations.
#pragma once

#include "phm/common/parameters.hpp"
#include "phm/common/processing_options.hpp"
#include "phm/prognostics/actuator_track.hpp"

#include <cstddef>
#include <memory>
#include <string>

namespace phm::prognostics {

struct PrognosticsConfig {
  PrognoserConfig prognoser;
  TrackConfig track() const {
    TrackConfig t;
    t.prognoser = prognoser;
    t.history_size = history_size;
    t.history_threads = history_threads;
    t.history_table = history_table;
    t.model = model;
    t.exposure = exposure;
    t.future = future;
    return t;
  }
  // "model": "paper" (Eq. 24 in flight hours) or "exposure" (Eq. 7 in the flown thermal exposure, with
  // the "exposure" object: docs/services/prognostics.md, "The exposure model").
  ModelKind model = ModelKind::kPaper;
  ExposureConfig exposure{};
  std::shared_ptr<const FutureExposure> future;  // built by finish() for the exposure model
  std::string feature = "fv";                    // the §4.1 selection on our plant (docs/services/feature.md)
  std::size_t history_size = 200;  // N: the last N features before detection; 0: every feature (TrackConfig)
  unsigned history_threads = 2;    // threads of a start's pass over the history: 1 or 2 (TrackConfig)
  bool history_table = true;       // the two-thread start's variates made at start-up (TrackConfig)
  service::ProcessingOptions processing;

  // Its keys (docs/services/prognostics.md, "Configuration"), and the rules between them (throws
  // service::ConfigError).
  void declare(service::Parameters& p);
  void finish(const service::Parameters& p);

 private:
  // The keys read into these; finish() turns them into the members above.
  std::string model_key_ = "paper";
  double threshold_ = 0.0;
  bool hazard_zone_given_ = false;
};

}  // namespace phm::prognostics
