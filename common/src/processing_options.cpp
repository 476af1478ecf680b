// processing_options.cpp: see processing_options.hpp.
#include "phm/common/processing_options.hpp"

#include <limits>

namespace phm::service {

void ProcessingOptions::declare_store(Parameters& p) {
  p.add("state_dir", state_dir, "directory of the embedded state store (\"\": no persistence)");
  p.add("max_uncommitted", max_uncommitted, "processed test ids not yet committed to the store, at most")
      .range(1, 1000);
}

void ProcessingOptions::declare_inputs(Parameters& p) {
  p.add("allowed_actuators", allowed_actuators, "actuator ids accepted ([]: any printable id)");
  p.add("max_queued_samples", max_queued_samples,
        "samples each input reader holds received and not yet taken (0: unlimited)")
      .range(0, std::numeric_limits<int32_t>::max());
  p.add("max_actuators", max_actuators, "actuators the service keeps state for; beyond, rejected")
      .range(1, std::numeric_limits<std::size_t>::max());
}

}  // namespace phm::service
