// processing_options.hpp: the options phm-feature, phm-anomaly and phm-prognostics share (keys of their
// configurations), without DDS: the cores' service configurations hold them (ProcessingNode uses them).
#pragma once

#include "phm/common/parameters.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace phm::service {

// The options of a processing node, keys of its configuration.
struct ProcessingOptions {
  std::string state_dir;  // empty: no persistence (tests, ad-hoc runs)
  // Processed test ids handed to the state writer and not yet committed, at most (then the loop waits):
  // well below the inputs' replay depth (1024 per actuator, topics.hpp).
  std::size_t max_uncommitted = 256;
  std::vector<std::string> allowed_actuators;  // empty: any printable id
  // Resource limit of each input reader: samples received and not yet taken, at most; a full reliable
  // reader does not acknowledge the next sample (back-pressure, up to the writers upstream). 0:
  // unlimited. Safe with Cyclone 0.10 only because no writer of the chain waits for acknowledgements
  // while its consumers are merely slow (service_dds_config, --max-unacked-kib; docs/reliability.md,
  // "Bounded readers").
  int32_t max_queued_samples = 1024;
  std::size_t max_actuators = 4096;  // actuators a node keeps state for; beyond, rejected

  // state_dir and max_uncommitted.
  void declare_store(Parameters& p);
  // allowed_actuators, max_queued_samples and max_actuators.
  void declare_inputs(Parameters& p);
};

}  // namespace phm::service
