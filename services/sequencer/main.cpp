// phm-sequencer: flies the missions and commands the pre-/post-flight tests of one surface.
#include "sequencer_node.hpp"

int main(int argc, char** argv) {
  return phm::service::node_main<phm::sequencer::SequencerNode>(
      "phm-sequencer", "phm-sequencer: the flight-control computer that flies the missions and commands the tests",
      argc, argv);
}
