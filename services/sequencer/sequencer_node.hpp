// sequencer_node.hpp: phm-sequencer, the flight-control computer of the simulated aircraft.
//
// It flies the missions (§5.1) and commands the pre-/post-flight tests (§4) on phm_test_command;
// it learns that a test ended from the simulators' phm_sim_truth (both actuators of the test report,
// or one reports an abort, or the test times out). It belongs to the simulated world, like the
// simulators, which is why it may read the ground truth: it ends the run at the monitored fault's
// end of life. PHM services never read phm_sim_truth.
#pragma once

#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/sequencer/check_schedule.hpp"

#include <map>
#include <memory>
#include <optional>
#include <set>

namespace phm::sequencer {

struct SequencerConfig {
  ScheduleConfig schedule;
  double rate_h_per_s = 0.0;     // flight hours per wall second; 0: as fast as the tests allow
  double max_hours = 0.0;        // 0: no limit
  double eol_fault_ratio = 0.6;  // end of life of the monitored fault (§6.1)
  double test_timeout_s = 10.0;  // a test not reported within this is aborted
  double sim_wait_s = 30.0;      // how long to wait for the simulators at start
  std::string state_dir;

  // Its keys (docs/services/sequencer.md, "Configuration"), and the rules between them (service::node_main).
  void declare(service::Parameters& p);
  void finish(const service::Parameters& p, service::CommonOptions& common);

 private:
  // The keys read into these; finish() turns them into the members above.
  std::vector<std::string> actuators_{schedule.actuator_a, schedule.actuator_b};
  std::string rate_ = "max";
};

class SequencerNode {
 public:
  using Config = SequencerConfig;
  SequencerNode(service::ServiceRuntime& runtime, SequencerConfig config);

 private:
  void on_truth();
  void on_status();
  void pump();
  void command(const PlannedTest& t);
  void persist();
  void finish(const std::string& why);

  service::ServiceRuntime& rt_;
  SequencerConfig config_;
  std::unique_ptr<state::StateStore> store_;
  CheckSchedule schedule_;
  dds::Publisher<phm_TestCommand> commands_;
  dds::Subscription<phm_SimTruth> truth_;
  dds::Subscription<phm_ServiceStatus> status_;
  std::set<std::string> sims_active_;
  std::map<uint64_t, std::set<std::string>> reported_;  // test id → actuators that reported
  std::map<uint64_t, bool> aborted_;
  std::chrono::steady_clock::time_point test_started_{};
  std::chrono::steady_clock::time_point resume_at_{};
  std::chrono::steady_clock::time_point started_;
  std::optional<std::chrono::steady_clock::time_point> sim_missing_since_;
  std::chrono::steady_clock::time_point rejoined_at_{};
  std::string testing_a_, testing_b_;  // the actuators of the test in progress
  double max_fault_ratio_ = 0.0;
  bool finishing_ = false;
};

}  // namespace phm::sequencer
