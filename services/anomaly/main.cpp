// phm-anomaly: per-actuator anomaly detection on the health feature, with a stated confidence (§5).
#include "anomaly_node.hpp"

int main(int argc, char** argv) {
  return phm::service::node_main<phm::anomaly::AnomalyNode>(
      "phm-anomaly", "phm-anomaly: health features in (phm_feature), detection status out (phm_anomaly)", argc, argv);
}
