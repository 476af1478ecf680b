// phm-prognostics: RUL percentiles per actuator from detection on (§6).
#include "prognostics_node.hpp"

int main(int argc, char** argv) {
  return phm::service::node_main<phm::prognostics::PrognosticsNode>(
      "phm-prognostics", "phm-prognostics: features and detections in, RUL percentiles out (phm_rul)", argc, argv);
}
