// ActuatorTrack: what phm-prognostics does for one actuator, as pure computation (no DDS, no database),
// so that the service and the evaluation (phm-eval) run the same code.
//
// Two input streams meet here: the feature series (one sample per monitored test) and the anomaly
// service's status per test. The prognosis is published from the first test the anomaly service
// declares faulty, k, on: an estimate at k and then after every feature (§6, Fig. 8). What the
// prognoser has seen at k depends on history_size:
//  - N > 0 (default 200): the last N features with test id <= k, kept in a history and observed at
//    the detection (Prognoser::initialize: N filter cycles and model fits, ~4 ms for N = 200, at the
//    start, which sets the latency of the first estimate).
//  - 0: every feature from the first. The prognoser observes each feature as it is processed, before
//    the detection too, so the start at k costs one prediction (and every feature before it one
//    filter cycle, ~27 us).
// Each gives the same sequence as a Prognoser fed those features; they differ in what it was fed. On
// the six tuning lives the whole series scored better than 200 features, on the 20 fleet lives worse
// (docs/history/performance-evaluation.md): 200 stays the default.
//
// Determinism. The two streams are independent on the bus, so a feature can overtake the status of
// its own test or of earlier tests. If features were appended to the history as they arrive, the
// history at the moment the detection arrives would depend on timing (a late detection finds later
// features in the history, and the oldest ones pushed out of it). So, until the prognosis has
// started, a feature with test id i waits until a status with test id >= i has arrived (the anomaly
// service publishes one status per accepted feature, in test order; a feature it rejected is released
// by the status of the next test). The output sequence is then a function of the two series only,
// whatever the arrival order, and a restart from serialize() continues it exactly.
// A waiting list longer than max_waiting (the anomaly service absent for that long) releases its
// oldest feature without a status; that is the one case where timing can matter, and it is reported.
#pragma once

#include "phm/plant_sim/exposure.hpp"
#include "phm/prognostics/exposure_prognoser.hpp"
#include "phm/prognostics/prognoser.hpp"

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace phm::prognostics {

// Which degradation model the track runs.
enum class ModelKind {
  kPaper,     // Eq. 24 in flight hours, tuned on-line (Prognoser, §6)
  kExposure,  // Eq. 7 in the thermal exposure of the flown segments (ExposurePrognoser)
};
[[nodiscard]] std::string_view to_string(ModelKind m) noexcept;

struct TrackConfig {
  PrognoserConfig prognoser;
  std::size_t history_size = 200;  // N: the last N features before the detection (at least min_fit_points);
                                   // 0: the prognoser follows every feature
  std::size_t max_waiting = 1024;  // features waiting for their anomaly status (the replay depth)
  unsigned history_threads = 1;    // Prognoser::initialize's threads at the start (the same result)
  bool history_table = true;       // Prognoser::prepare_history_start on construction (the same result;
                                   // 6 MB per process for the default 200 and 500 particles). false makes
                                   // none, but a start reads one made by anything else in the process
  ModelKind model = ModelKind::kPaper;
  ExposureConfig exposure{};                     // kExposure: the flown exposure and the future missions
  std::shared_ptr<const FutureExposure> future;  // kExposure: the futures, built once by the owner
};

enum class TrackReject {
  kNone,
  kNonFiniteFeature,
  kBadFlightHours,     // not finite, or negative
  kOutOfOrderTestId,   // test id not above the last one received
  kTimeWentBackwards,  // flight hours below the last received (equal is allowed: §5.1 checks
                       // at the same flight hours, the Prognoser's repeated-time policy decides)
  kFilterRefused,      // the Prognoser refused the sample (its reason in the detail)
};
[[nodiscard]] std::string_view to_string(TrackReject r) noexcept;

// One estimate to publish: after the feature of test_id (or at the detection's test).
struct TrackOutput {
  std::uint64_t test_id = 0;
  double flight_hours = 0.0;
  RulEstimate estimate;
};

struct TrackResult {
  TrackReject reject = TrackReject::kNone;  // the input (or, kFilterRefused, a released feature) refused
  std::string detail;
  std::vector<TrackOutput> outputs;  // in order
  bool started = false;              // the prognosis started on this input
  std::size_t forced_releases = 0;   // features released without their status (max_waiting reached)
  // kExposure: a feature released without the test command of its test (max_waiting reached), and a
  // command that came after the feature of its test had been processed (its missions still count).
  std::size_t missing_commands = 0;
  std::size_t late_commands = 0;
};

class ActuatorTrack {
 public:
  explicit ActuatorTrack(TrackConfig config);

  TrackResult on_feature(std::uint64_t test_id, double flight_hours, double value);
  TrackResult on_anomaly(std::uint64_t test_id, bool detected);
  // kExposure: the segments a test command of this actuator's surface carried (phm_test_command, the
  // actuator monitored or opposing). Commands at or below the highest test id seen are repeats (a
  // retried test, the replay after a restart) and ignored; each mission's segments count once. The
  // caller validated the segments (plant::walk_segment throws on impossible ones). A feature of test k
  // waits until a command with test id >= k has been applied. Ignored under kPaper.
  TrackResult on_test_command(std::uint64_t test_id, std::span<const plant::ReportedSegment> segments);
  [[nodiscard]] const plant::ExposureClock& exposure_clock() const noexcept { return clock_; }
  [[nodiscard]] const std::optional<ExposurePrognoser>& exposure_prognoser() const noexcept {
    return exposure_prognoser_;
  }

  [[nodiscard]] bool started() const noexcept { return started_; }  // the prognosis is published
  [[nodiscard]] bool streaming() const noexcept { return streaming_; }
  [[nodiscard]] std::uint64_t detected_at_test() const noexcept { return detected_at_test_; }
  [[nodiscard]] std::uint64_t last_test_id() const noexcept { return last_arrived_id_; }
  [[nodiscard]] std::size_t waiting() const noexcept { return waiting_.size(); }
  [[nodiscard]] const std::optional<Prognoser>& prognoser() const noexcept { return prognoser_; }

  // Exact persistence (doubles as hex floats, the prognoser's arrays as base64 of their bytes).
  // deserialize() also reads format /1 and the state written by the service before this class existed
  // (history, detected_at_test, pending_detection, last_test_id, prognoser). A track keeps the mode it
  // was written in (streaming or history); a /1 track before its start, read with history_size 0,
  // becomes a streaming one by observing its history (what its start would have done). The reason on
  // malformed or inconsistent text.
  [[nodiscard]] std::string serialize() const;
  [[nodiscard]] static util::Result<ActuatorTrack> deserialize(const TrackConfig& config, const std::string& text);
  static constexpr std::string_view kFormat = "phm.prognostics.track/2";
  static constexpr std::string_view kFormatV1 = "phm.prognostics.track/1";

 private:
  struct Entry {
    std::uint64_t test_id = 0;
    double flight_hours = 0.0;
    double value = 0.0;
    double exposure_h = 0.0;  // kExposure: the exposure at the test (set when the feature is processed)
  };
  [[nodiscard]] bool exposure_mode() const noexcept { return config_.model == ModelKind::kExposure; }
  [[nodiscard]] bool has_prognoser() const noexcept {
    return prognoser_.has_value() || exposure_prognoser_.has_value();
  }
  void make_prognoser();
  [[nodiscard]] RulEstimate predict_now() const;
  [[nodiscard]] double exposure_at(std::uint64_t test_id) const;
  void drain(TrackResult& out, bool force_all);
  void process(const Entry& e, TrackResult& out);
  void start(std::uint64_t detection_test_id, TrackResult& out);
  void observe(const Entry& e, TrackResult& out, bool publish);
  void to_streaming_if_configured();
  [[nodiscard]] std::vector<FeatureSample> history_up_to(
      std::uint64_t test_id) const;  // features of history_ with test id <= test_id

  TrackConfig config_;
  bool streaming_ = false;              // history_size 0 when created (kept across restarts)
  bool started_ = false;                // the detection was processed: estimates are published
  std::deque<Entry> history_;           // history mode: processed features before the start (the last history_size)
  std::deque<Entry> waiting_;           // received, waiting for the anomaly status of their test
  std::optional<Prognoser> prognoser_;  // streaming: from the first processed feature; history: from the start
  std::optional<std::uint64_t> pending_detection_;  // detection seen, its feature not processed yet
  std::uint64_t detected_at_test_ = 0;
  std::uint64_t anomaly_seen_ = 0;     // highest test id of an anomaly status received
  std::uint64_t last_arrived_id_ = 0;  // highest feature test id received (processed or waiting)
  std::uint64_t last_processed_id_ = 0;
  double last_arrived_h_ = -1.0;  // flight hours of that feature (-1: none yet)
  // kExposure.
  std::optional<ExposurePrognoser> exposure_prognoser_;
  plant::ExposureClock clock_;
  std::uint64_t command_seen_ = 0;  // highest test id of an applied command
  // (test id of a command, exposure after it), for the features not processed yet; the first is the base.
  std::deque<std::pair<std::uint64_t, double>> command_marks_;
};

}  // namespace phm::prognostics
