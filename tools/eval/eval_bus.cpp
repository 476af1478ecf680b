// eval_bus.cpp: see eval_bus.hpp.
#include "eval_bus.hpp"

#include "phm/common/child_process.hpp"

#include "eval_summary.hpp"
#include "phm/common/idl_util.hpp"
#include "phm/common/topics.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace phm::eval {

namespace {

using process::ChildProcess;

bool close_rel(double a, double b, double tol) {
  if (std::isnan(a) && std::isnan(b)) return true;
  if (a == b) return true;
  return std::abs(a - b) <= tol * std::max({1.0, std::abs(a), std::abs(b)});
}

}  // namespace

BusComparison run_bus_and_compare(const std::vector<Dataset>& datasets, const PipelineOptions& options,
                                  const std::vector<LifeResult>& in_process, const BusOptions& bus,
                                  const std::filesystem::path& work_dir) {
  BusComparison result;
  result.ok = true;
  std::ostringstream text;
  const Configuration& cfg = options.configurations.at(0);
  text << "bus run (" << cfg.name() << ", live processes on loopback, domain " << bus.domain << "):\n";
  const std::string dds_uri = "file://" + bus.dds_config;
  for (std::size_t i = 0; i < datasets.size(); ++i) {
    const Dataset& d = datasets[i];
    const auto t0 = std::chrono::steady_clock::now();
    const std::filesystem::path dir = work_dir / d.name;
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "scenario.scn") << d.text;
    std::ofstream(dir / "feature.json") << bus.feature_config.dump(2);
    std::ofstream(dir / "anomaly.json") << cfg.anomaly_json.dump(2);
    std::ofstream(dir / "prognostics.json") << cfg.prognostics_json.dump(2);
    const std::string dom = std::to_string(bus.domain);
    auto cmd = [&](const std::string& exe, std::vector<std::string> args) {
      std::vector<std::string> v{(bus.bin_dir / exe).string()};
      v.insert(v.end(), args.begin(), args.end());
      v.insert(v.end(), {"--domain", dom, "--dds-config", dds_uri, "--log-level", "warn"});
      return v;
    };
    dds::Participant participant(bus.domain, dds_uri);
    dds::Subscription<phm_SimTruth> truth_sub(participant);
    dds::Subscription<phm_FeatureSample> feature_sub(participant);
    dds::Subscription<phm_AnomalyStatus> anomaly_sub(participant);
    dds::Subscription<phm_RulEstimate> rul_sub(participant);
    const ema_sim::Scenario& sc = d.scenario;
    const std::string a0 = sc.actuators[0].id, a1 = sc.actuators[1].id;
    std::vector<std::unique_ptr<ChildProcess>> services;
    services.push_back(std::make_unique<ChildProcess>("feature",
                                                      cmd("phm-feature", {"--config", (dir / "feature.json").string()}),
                                                      dir));
    services.push_back(std::make_unique<ChildProcess>("anomaly",
                                                      cmd("phm-anomaly", {"--config", (dir / "anomaly.json").string()}),
                                                      dir));
    services.push_back(
        std::make_unique<ChildProcess>("prognostics",
                                       cmd("phm-prognostics", {"--config", (dir / "prognostics.json").string()}), dir));
    for (const std::string& a : {a0, a1}) {
      services.push_back(
          std::make_unique<ChildProcess>(a,
                                         cmd("phm-ema-sim", {"--actuator", a, "--surface", sc.surface, "--scenario",
                                                             (dir / "scenario.scn").string(), "--plant", bus.plant}),
                                         dir));
    }
    std::ostringstream hours;
    hours.precision(17);
    hours << hours_limit(d, bus.max_hours);
    // Let the services' readers match before the first command (transient-local covers the rest).
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ChildProcess sequencer("sequencer",
                           cmd("phm-sequencer",
                               {"--surface", sc.surface, "--actuators", a0, a1, "--seed",
                                std::to_string(d.sequencer_seed), "--rate", "max", "--hours", hours.str()}),
                           dir);

    LifeResult life;
    life.dataset = d.name;
    life.actuators = {a0, a1};
    for (int a = 0; a < 2; ++a) {
      life.winding_fault[a] = sc.actuators[a].fault_phase.has_value();
      life.magnet_health[a] = sc.actuators[a].magnet_health;
    }
    life.outputs.resize(1);
    std::map<std::uint64_t, TestRecord> tests;
    std::size_t features = 0, statuses = 0;
    auto idx = [&](const std::string& id) { return id == a0 ? 0 : 1; };
    auto drain = [&] {
      truth_sub.reader().take_each([&](const phm_SimTruth& t, const dds_sample_info_t&) {
        TestRecord& r = tests[t.test_id];
        r.test_id = t.test_id;
        r.flight_hours = t.flight_hours;
        r.plant_ok = !t.aborted;
        r.wf_true[idx(idl::get_string(t.actuator_id))] = std::max({t.fault_ratio_a, t.fault_ratio_b, t.fault_ratio_c});
      });
      feature_sub.reader().take_each([&](const phm_FeatureSample& f, const dds_sample_info_t&) {
        ++features;
        tests[f.test_id].monitored = idx(idl::get_string(f.actuator_id));
        tests[f.test_id].feature_ok = true;
      });
      anomaly_sub.reader().take_each([&](const phm_AnomalyStatus& s, const dds_sample_info_t&) {
        ++statuses;
        ActuatorOutputs& o = life.outputs[0][idx(idl::get_string(s.actuator_id))];
        o.anomaly.push_back(AnomalyRecord{s.test_id, s.flight_hours, s.confidence, static_cast<bool>(s.detected)});
      });
      rul_sub.reader().take_each([&](const phm_RulEstimate& r, const dds_sample_info_t&) {
        ActuatorOutputs& o = life.outputs[0][idx(idl::get_string(r.actuator_id))];
        o.rul.push_back(
            RulRecord{r.test_id, r.flight_hours, static_cast<bool>(r.valid), r.rul_p05_h, r.rul_p50_h, r.rul_p95_h});
      });
    };
    const auto deadline = t0 + std::chrono::duration<double>(bus.life_timeout_s);
    while (sequencer.running() && std::chrono::steady_clock::now() < deadline) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // The services finish the last samples: wait until the status count stops growing.
    std::size_t last = static_cast<std::size_t>(-1);
    for (int quiet = 0; quiet < 10 && std::chrono::steady_clock::now() < deadline;) {
      drain();
      if (statuses == last && statuses >= features)
        ++quiet;
      else
        quiet = 0;
      last = statuses;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    drain();
    const int seq_code = sequencer.wait(std::chrono::milliseconds(0)).value_or(-1);
    for (auto& s : services) s->stop(SIGTERM, std::chrono::milliseconds(5000));
    for (auto& [id, r] : tests) life.tests.push_back(r);
    // The detection of each actuator as the in-process run records it.
    for (int a = 0; a < 2; ++a) {
      ActuatorOutputs& o = life.outputs[0][a];
      for (const AnomalyRecord& r : o.anomaly) {
        if (r.detected && !o.detection_test) {
          o.detection_test = r.test_id;
          o.detection_h = r.flight_hours;
          auto it = tests.find(r.test_id);
          if (it != tests.end()) o.wf_at_detection = it->second.wf_true[a];
        }
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // Compare with the in-process life.
    const LifeResult& ref = in_process.at(i);
    std::size_t compared = 0, mismatches = 0;
    double worst = 0.0;
    std::ostringstream first_diff;
    auto note = [&](const std::string& what) {
      if (mismatches++ == 0) first_diff << what;
    };
    if (seq_code != 0) note("phm-sequencer exit " + std::to_string(seq_code));
    if (ref.tests.size() != life.tests.size()) {
      note("tests: bus " + std::to_string(life.tests.size()) + ", in-process " + std::to_string(ref.tests.size()));
    }
    for (std::size_t k = 0; k < std::min(ref.tests.size(), life.tests.size()); ++k) {
      const TestRecord &x = ref.tests[k], &y = life.tests[k];
      ++compared;
      if (x.test_id != y.test_id || std::abs(x.wf_true[0] - y.wf_true[0]) > 1e-12 ||
          std::abs(x.wf_true[1] - y.wf_true[1]) > 1e-12) {
        note("truth of test " + std::to_string(x.test_id));
      }
    }
    for (int a = 0; a < 2; ++a) {
      const auto &xa = ref.outputs.at(0)[a].anomaly, &ya = life.outputs[0][a].anomaly;
      if (xa.size() != ya.size()) {
        note(life.actuators[a] + " anomaly statuses: bus " + std::to_string(ya.size()) + ", in-process " +
             std::to_string(xa.size()));
      }
      for (std::size_t k = 0; k < std::min(xa.size(), ya.size()); ++k) {
        ++compared;
        worst = std::max(worst, std::abs(xa[k].confidence - ya[k].confidence));
        if (xa[k].test_id != ya[k].test_id || xa[k].detected != ya[k].detected ||
            !close_rel(xa[k].confidence, ya[k].confidence, bus.rel_tolerance)) {
          note(life.actuators[a] + " anomaly at test " + std::to_string(xa[k].test_id));
        }
      }
      const auto &xr = ref.outputs.at(0)[a].rul, &yr = life.outputs[0][a].rul;
      if (xr.size() != yr.size()) {
        note(life.actuators[a] + " RUL estimates: bus " + std::to_string(yr.size()) + ", in-process " +
             std::to_string(xr.size()));
      }
      for (std::size_t k = 0; k < std::min(xr.size(), yr.size()); ++k) {
        ++compared;
        for (auto [p, q] : {std::pair{xr[k].p05, yr[k].p05}, {xr[k].p50, yr[k].p50}, {xr[k].p95, yr[k].p95}}) {
          if (std::isfinite(p) && std::isfinite(q))
            worst = std::max(worst, std::abs(p - q) / std::max(1.0, std::abs(p)));
          if (!close_rel(p, q, bus.rel_tolerance))
            note(life.actuators[a] + " RUL at test " + std::to_string(xr[k].test_id));
        }
        if (xr[k].test_id != yr[k].test_id || xr[k].valid != yr[k].valid)
          note(life.actuators[a] + " RUL test/valid " + std::to_string(xr[k].test_id));
      }
    }
    life.t_eol_h = ref.t_eol_h;  // the continuous truth is not on the bus (phm_sim_truth is per test)
    life.final_hours = life.tests.empty() ? 0.0 : life.tests.back().flight_hours;
    life.wall_s = wall;
    text << "  " << d.name << ": " << life.tests.size() << " tests, " << compared << " samples compared, " << mismatches
         << " mismatches" << (mismatches ? " (first: " + first_diff.str() + ")" : "") << ", largest difference "
         << worst << ", " << wall << " s wall\n";
    if (mismatches) result.ok = false;
    result.lives.push_back(std::move(life));
  }
  // The summary figures of the bus run (configuration 0) against the in-process ones.
  const SummaryOptions so;
  const ConfigSummary sb = summarize(result.lives, 0, cfg, so);
  std::vector<LifeResult> ref(in_process.begin(), in_process.begin() + static_cast<long>(result.lives.size()));
  const ConfigSummary si = summarize(ref, 0, cfg, so);
  auto fig = [&](const char* name, double a, double b) {
    const bool same = close_rel(a, b, bus.rel_tolerance);
    if (!same) result.ok = false;
    text << "  " << name << ": in-process " << a << ", bus " << b << (same ? "" : "  DIFFERENT") << '\n';
  };
  fig("mean W_f at detection", si.mean_wf_at_detection, sb.mean_wf_at_detection);
  fig("type I rate", si.type1_rate, sb.type1_rate);
  fig("type II rate", si.type2_rate, sb.type2_rate);
  fig("mean RA", si.mean_ra, sb.mean_ra);
  fig("mean CRA at end", si.mean_cra, sb.mean_cra);
  text << "  tolerance: relative " << bus.rel_tolerance
       << " on confidences, RUL percentiles and figures; 1e-12 on W_f; " << (result.ok ? "SAME" : "NOT THE SAME")
       << '\n';
  result.text = text.str();
  return result;
}

}  // namespace phm::eval
