// eval_pipeline.hpp: one seeded life (§5.1) flown in-process through the libraries the services run.
//
// Per data set (a scenario of services/ema_sim/core and the sequencer seed = the scenario's seed, as
// tools/demo.sh starts them):
//   phm-sequencer    sequencer::CheckSchedule (MissionPlanner inside): 4 tests per mission, roles inverted;
//   phm-ema-sim x2   ema_sim::apply_missions (Eq. 4 thermal, Eq. 7 growth) on each actuator named by the
//                    command, then plant::run_pair_test in co-simulation (the bus protocol, in-process);
//   phm-feature      feature::validate_and_track + compute_features on the monitored window only;
//   phm-anomaly      anomaly::make_detector per actuator, observe() per feature (node rules mirrored);
//   phm-prognostics  prognostics::ActuatorTrack (the node's own per-actuator core): every feature and
//                    every anomaly status in, the RUL estimates it publishes out.
// Configurations come from the nodes' own from_json (deploy/config/*.json), so thresholds and defaults
// are the services'. Many (feature, detector) configurations run on the same plant tests: the plant is
// the expensive part and every feature of a window is computed anyway.
#pragma once

#include "phm/anomaly/detection_track.hpp"
#include "phm/ema_sim/degradation.hpp"
#include "phm/ema_sim/scenario.hpp"
#include "phm/ema_sim/test_command.hpp"
#include "phm/feature/feature_config.hpp"
#include "phm/feature/features.hpp"
#include "phm/plant_sim/params.hpp"
#include "phm/prognostics/actuator_track.hpp"
#include "phm/prognostics/prognostics_config.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace phm::eval {

// A data set that cannot be read (a missing or malformed scenario file or list), naming the file.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr std::size_t kFeatureCount = feature::kFeatureNames.size();
using FeatureVector = std::array<double, kFeatureCount>;

struct Dataset {
  std::string name;    // file stem or "life_NN"
  std::string source;  // scenario file, or "generated"
  std::string text;    // the scenario text (written to DIR/scenarios/ for --bus and for people)
  ema_sim::Scenario scenario;
  std::uint64_t sequencer_seed = 1;  // = scenario.seed (tools/demo.sh)
  double hours_limit = 0.0;          // index.tsv hours_limit (0: to end of life)
};

// splitmix64 of (base, index).
std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index);

// The §5.1 lives drawn from `seed`: life i has seed derive_seed(seed, i), fault in phase a of the first
// actuator from W_f,0 = 1e-4, degradation_speed ~ U[0.75, 1.5] (lives of about 600 to 300 flight hours,
// docs/plant-model.md), the second actuator healthy. The text is parsed by ema_sim::parse_scenario.
std::vector<Dataset> generate_datasets(int count, std::uint64_t seed, double speed_min = 0.75, double speed_max = 1.5);
// A directory (every *.scn, sorted by name) or a list file: one path per line, relative to the list's
// folder, '#' comments; or a tab-separated table whose header names the columns `file` and optionally
// `hours_limit` and `kind` (deploy/scenarios/index.tsv; `kinds` keeps the rows of those kinds, empty: all).
// At most `count` (0: all). Throws DatasetError naming the file.
std::vector<Dataset> load_datasets(const std::filesystem::path& path, int count,
                                   const std::vector<std::string>& kinds = {});
// The flight-hour limit of a life: the smaller positive one of the data set's and the run's (0: none).
double hours_limit(const Dataset& d, double run_max_hours);
Dataset dataset_from_text(const std::string& name, const std::string& source, const std::string& text);

// One (feature, detector) configuration as the two services would run it.
struct Configuration {
  std::string feature;
  std::string detector;         // "data" | "pf"
  std::string model = "paper";  // phm-prognostics' "model": "paper" | "exposure"
  anomaly::DetectionConfig anomaly;
  prognostics::PrognosticsConfig prognostics;
  nlohmann::json anomaly_json, prognostics_json;  // the files --bus hands to the services
  std::string name() const { return feature + "/" + detector + (model == "paper" ? "" : "/" + model); }
  // File-name form: feature_detector, and _exposure for the exposure model.
  std::string stem() const { return feature + "_" + detector + (model == "paper" ? "" : "_" + model); }
};

// deploy/config/anomaly.json (detector data) or anomaly_pf_map.json (detector pf, detector.map = maps[feature])
// and prognostics.json with feature = `feature` (its "threshold" kept only when it is the file's own
// feature; otherwise the service's per-feature default applies). Throws service::ConfigError with the
// service's reason when the services would refuse the configuration (e.g. pf on a non-monotone map).
Configuration make_configuration(const std::filesystem::path& config_dir, const std::string& feature,
                                 const std::string& detector);
// Overrides for tests: explicit files (empty: the deploy/config default).
// `model` empty: the prognostics file's own ("paper" when it names none).
Configuration make_configuration_from(const nlohmann::json& anomaly_file, const nlohmann::json& prognostics_file,
                                      const std::string& feature, const std::string& detector,
                                      const std::string& model = "");
nlohmann::json read_json_file(const std::filesystem::path& path);

struct PipelineOptions {
  feature::FeatureConfig feature;  // deploy/config/feature.json
  std::vector<Configuration> configurations;
  plant::PlantParams params = plant::default_params();
  ema_sim::DegradationLaw law = ema_sim::default_law();
  double eol_fault_ratio = 0.6;  // phm-sequencer --eol-fault-ratio default (§6.1)
  double max_hours = 0.0;        // phm-sequencer --hours (0: until end of life)
  ema_sim::PlantSettings plant;  // phm-ema-sim inverter, fault_model, plant (its defaults)
};

struct TestRecord {
  std::uint64_t test_id = 0;
  double flight_hours = 0.0;
  int monitored = 0;  // index of the monitored actuator in Life::actuators
  bool post_flight = false;
  std::array<double, 2> wf_true{};  // max W_f over the phases of each actuator after this test's segments
  bool plant_ok = true;
  bool feature_ok = false;  // the window passed validate_and_track
  FeatureVector features{};
  // What the test command carried (phm_test_command): the ground temperature at the test and the
  // segments flown since the previous check (phm-prognostics' exposure model reads them).
  double ambient_c = kNaN;
  std::vector<ema_sim::SegmentInput> segments;
};

struct AnomalyRecord {
  std::uint64_t test_id = 0;
  double flight_hours = 0.0;
  double confidence = 0.0;
  bool detected = false;
};

struct RulRecord {
  std::uint64_t test_id = 0;
  double flight_hours = 0.0;
  bool valid = false;
  double p05 = kNaN, p50 = kNaN, p95 = kNaN;
};

// What one configuration published for one actuator over the life.
struct ActuatorOutputs {
  std::vector<AnomalyRecord> anomaly;
  std::vector<RulRecord> rul;
  std::optional<std::uint64_t> detection_test;
  double detection_h = kNaN;
  double wf_at_detection = kNaN;  // true W_f of the actuator at the detection's test
  std::size_t anomaly_rejected = 0, prognostics_rejected = 0;
};

struct LifeResult {
  std::string dataset;
  std::array<std::string, 2> actuators;
  std::array<bool, 2> winding_fault{};  // the scenario grows a short in this actuator
  std::array<double, 2> magnet_health{1.0, 1.0};
  std::vector<TestRecord> tests;
  std::vector<std::array<ActuatorOutputs, 2>> outputs;  // [configuration][actuator]
  double t_eol_h = kNaN;  // true end of life of the winding fault (W_f = eol), NaN when not reached
  double final_hours = 0.0;
  std::size_t plant_failures = 0;
  std::string first_plant_error;
  double wall_s = 0.0;
  std::string error;  // non-empty when the life could not be flown
};

// Per life: tests done so far (for the progress bar), thread-safe.
struct Progress {
  std::atomic<std::size_t> tests{0};
  std::atomic<std::size_t> lives_done{0};
  std::vector<std::atomic<double>>* life_fraction = nullptr;  // log-W_f progress towards eol, per life
};

// A life is flown once (the plant, the sequencer, the truth, phm-feature's windows: fly_life) and then
// scored by every configuration (phm-anomaly and phm-prognostics on the recorded features: score_life).
// The features do not depend on the configurations, so run_life = fly_life + score_life computes what the
// services publish, and a recorded life (write_life_record) can be scored again with other settings.
LifeResult fly_life(const Dataset& dataset, const PipelineOptions& options, Progress* progress = nullptr,
                    std::size_t life_index = 0);
// Replaces life.outputs with one entry per options.configurations.
void score_life(LifeResult& life, const PipelineOptions& options);
LifeResult run_life(const Dataset& dataset, const PipelineOptions& options, Progress* progress = nullptr,
                    std::size_t life_index = 0);
// score_life on every life, on `jobs` threads.
void score_lives(std::vector<LifeResult>& lives, const PipelineOptions& options, int jobs);

// Index of a feature name in kFeatureNames; throws std::invalid_argument for an unknown name.
std::size_t feature_index(std::string_view name);

// A finite double as a JSON number, NaN and infinities as null (summary.json, life records).
inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The flown part of a life (everything but the configurations' outputs) as JSON (format
// "phm.eval.life/2"): every double is written so that it reads back bit for bit (NaN as null).
// read_life_record throws std::runtime_error naming the file on a malformed record.
void write_life_record(const std::filesystem::path& path, const LifeResult& life);
LifeResult read_life_record(const std::filesystem::path& path);

// Runs every life on `jobs` threads (each life independent and seeded: the results do not depend on jobs).
std::vector<LifeResult> run_lives(const std::vector<Dataset>& datasets, const PipelineOptions& options, int jobs,
                                  Progress* progress = nullptr);

}  // namespace phm::eval
