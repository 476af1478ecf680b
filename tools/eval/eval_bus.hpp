// eval_bus.hpp: phm-eval --bus: the same data sets through the live processes on loopback.
//
// Per life, in its own run directory: phm-feature, phm-anomaly and phm-prognostics with the primary
// configuration's files, two phm-ema-sim with the life's scenario, and phm-sequencer with its seed and
// --hours, all on the loopback Cyclone configuration (deploy/dds/cyclone-loopback.xml). The evaluation
// process listens to phm_sim_truth, phm_feature, phm_anomaly and phm_rul until the sequencer has ended
// the life and every feature has its detection status. The services run ONE configuration at a time
// (a phm-prognostics does not tell the phm_anomaly samples of two detectors apart), so the bus run
// checks the primary configuration. Children get PR_SET_PDEATHSIG(SIGKILL) and are stopped by their pid.
#pragma once

#include "eval_pipeline.hpp"

#include <filesystem>
#include <string>

namespace phm::eval {

struct BusOptions {
  std::filesystem::path bin_dir;
  std::string dds_config;  // path of the Cyclone XML
  std::uint32_t domain = 60;
  double max_hours = 0.0;
  std::string plant = "reference";  // phm-ema-sim --plant
  nlohmann::json feature_config;
  double life_timeout_s = 3600.0;
  // Tolerances of the comparison (relative, on confidences and RUL percentiles; absolute on W_f).
  double rel_tolerance = 1e-9;
};

struct BusComparison {
  bool ok = false;
  std::string text;               // per life: counts compared, mismatches, largest differences
  std::vector<LifeResult> lives;  // what the bus published, in the in-process layout (configuration 0)
};

// Runs every data set on the bus (one after the other) and compares with the in-process lives.
BusComparison run_bus_and_compare(const std::vector<Dataset>& datasets, const PipelineOptions& options,
                                  const std::vector<LifeResult>& in_process, const BusOptions& bus,
                                  const std::filesystem::path& work_dir);

}  // namespace phm::eval
