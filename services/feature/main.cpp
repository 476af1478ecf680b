// phm-feature: computes the health features of every monitored acquisition window (§4, §7).
#include "feature_node.hpp"

#include <malloc.h>

int main(int argc, char** argv) {
  // A received window is one 180 kB allocation (Cyclone's sample), above glibc's initial mmap threshold:
  // every window was mmapped, touched page by page and unmapped again. Below 4 MB they now come from
  // the heap, and up to 32 MB of freed memory is kept for the next ones instead of being returned and
  // faulted in again (the reader's queue is bounded, max_queued_windows, so this is bounded too).
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  mallopt(M_TRIM_THRESHOLD, 32 << 20);
  return phm::service::node_main<phm::feature::FeatureNode>(
      "phm-feature", "phm-feature: phase-current windows in (phm_phase_currents), health features out (phm_feature)",
      argc, argv);
}
