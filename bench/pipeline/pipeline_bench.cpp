// pipeline_bench.cpp: bench/pipeline (issue 9, "Load and speed"). Not a ctest: run by hand or by
// bench/pipeline/run.sh, figures in docs/performance.md ("Pipeline").
//
// Replays recorded acquisition windows for N actuators through the real phm-feature, phm-anomaly and
// phm-prognostics processes on loopback DDS and measures, in one run:
//  - the sustained rate (windows/s) at which features, anomaly statuses and RUL estimates come out, and
//    end_to_end_windows_per_s: all windows over the time from the first write to the last output of
//    the last stage (the whole chain, every prediction to end of life included);
//  - the latency from a window's publication to its feature, anomaly status and RUL estimate (p50, p99),
//    on this host's one clock, two ways: to the bench's reception of the output (latency_*), and to the
//    output's publication, its DDS source timestamp (published_latency_*, the issue's "publication to
//    publication": without the time the output waits for the bench's receiving loop). The first RUL
//    estimate of each actuator (the particle filter's initialisation) is reported apart from the later
//    ones;
//  - each service's CPU time per window (/proc/PID/stat utime+stime) and peak memory (VmHWM).
// The windows are one degrading life of the plant model (W_f of phase a from 0 to 0.6 over the life,
// seeded §4.1 variations), recorded once with plant::run_pair_test into --record (a file in the build
// dir, not in the repo) and replayed for every actuator with its own id, so every actuator is detected
// part-way and its prognosis runs to end of life.
//
//   phm-pipeline-bench --bin DIR --dds-config URI [--domain 79] [--actuators 20] [--life 60]
//                      [--stage feature|chain] [--rate 0 (max) | windows/s] [--json out.json]
//                      [--stall-at S --stall-for 1.5]   (phm-feature SIGSTOPped for a while)
//                      [--stall-service phm-prognostics] (another service stalled instead)
//                      [--writers N]                    (N threads write, each a share of the actuators
//                                                        with its own DDS writer)
//                      [--replay-depth 1]               (windows per actuator the bench's writers keep
//                                                        for late joiners; phm-ema-sim keeps 32)
//                      [--feature-config FILE]          (phm-feature's --config, e.g. {"workers": 1})
//                      [--prognostics-config FILE]      (phm-prognostics' --config, e.g. {"history_size": 0})
//                      [--latency-csv FILE]             (each window: when written, each stage's latency)
#include "phm/common/idl_util.hpp"
#include "phm/common/service.hpp"
#include "phm/plant_sim/pair_test.hpp"
#include "phm/plant_sim/params.hpp"
#include "recorded_life.hpp"

#include <malloc.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <thread>

namespace {

using namespace phm;
using bench::Recorded;
using bench::load;
using bench::record_life;
using bench::save;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> a;
    for (const std::string& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
  return pid;
}

struct ProcStat {
  double cpu_s = 0.0;
  uint64_t hwm_kb = 0;
  double minor_faults = 0.0;  // page faults served without I/O: mostly first touches of fresh memory
};
ProcStat proc_stat(pid_t pid) {
  ProcStat s;
  std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(st, line);
  const auto close = line.rfind(')');
  if (close != std::string::npos) {
    std::istringstream rest(line.substr(close + 2));
    std::string f;
    std::vector<std::string> fields;
    while (rest >> f) fields.push_back(f);
    // fields[0] is field 3 (state); minflt is field 10, utime 14, stime 15.
    if (fields.size() > 13) {
      s.minor_faults = std::stod(fields[7]);
      s.cpu_s = (std::stod(fields[11]) + std::stod(fields[12])) / static_cast<double>(sysconf(_SC_CLK_TCK));
    }
  }
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") status >> s.hwm_kb;
  }
  return s;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1,
                                 static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1))));
  return v[i];
}

struct Options {
  service::CommonOptions common;
  std::string bin;
  std::string record;
  std::string stage = "chain";
  std::size_t actuators = 20;
  std::size_t life = 200;
  double rate = 0.0;
  std::string json_file;
  double timeout_s = 300.0;
  std::size_t writers = 1;
  // The windows' replay history per actuator (the durability service's depth) of the bench's writers.
  int32_t replay_depth = 1;
  std::string feature_config;      // --config of phm-feature (e.g. {"workers": 1})
  std::string prognostics_config;  // --config of phm-prognostics (e.g. {"history_size": 0})
  std::string anomaly_config;      // --config of phm-anomaly (e.g. {"max_queued_samples": 1024})
  double stall_at_s = 0.0;         // > 0: SIGSTOP phm-feature this long after the first write ...
  double stall_for_s = 1.5;        // ... for this long (below the 2 s participant lease of the loopback config)
  std::string stall_service = "phm-feature";
  std::string latency_csv;  // one row per window: when it was written and each stage's latency
};

}  // namespace

int main(int argc, char** argv) {
  // The writer serialises a 180 kB sample per write: keep those allocations on the heap (see
  // services/feature/main.cpp) so that the bench's writer is not slowed by page faults.
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  mallopt(M_TRIM_THRESHOLD, 32 << 20);
  service::ShutdownSignals signals;
  Options o;
  o.common.domain = 79;
  // The bench's own writers: Cyclone's adaptive history unless --max-unacked-kib says otherwise (the
  // services keep their own default, 16 MiB, docs/reliability.md).
  o.common.max_unacked_kib = 0;
  CLI::App app{"phm-pipeline-bench: recorded windows through phm-feature, phm-anomaly and phm-prognostics"};
  service::Parameters params("phm-pipeline-bench");
  service::add_common_options(app, params, o.common);
  params.add_to(app);
  app.add_option("--bin", o.bin, "directory of the phm executables")->required();
  app.add_option("--record", o.record, "file of the recorded life (made when missing or of another length)")
      ->required();
  app.add_option("--stage", o.stage, "'feature' (phm-feature alone) or 'chain' (all three)");
  app.add_option("--actuators", o.actuators, "actuators replayed")->check(CLI::Range(1, 1000));
  app.add_option("--life", o.life, "windows in the recorded life")->check(CLI::Range(10, 2000));
  app.add_option("--rate", o.rate, "windows/s offered (0: as fast as the writer goes)");
  app.add_option("--json", o.json_file, "write the figures as JSON");
  app.add_option("--timeout", o.timeout_s, "seconds to wait for the outputs");
  app.add_option("--feature-config", o.feature_config, "JSON configuration file given to phm-feature");
  app.add_option("--prognostics-config", o.prognostics_config, "JSON configuration file given to phm-prognostics");
  app.add_option("--anomaly-config", o.anomaly_config, "JSON configuration file given to phm-anomaly");
  app.add_option("--writers", o.writers,
                 "threads writing the windows (each a share of the actuators, its own DDS writer)")
      ->check(CLI::Range(1, 8));
  app.add_option("--replay-depth", o.replay_depth,
                 "windows per actuator the bench's writers keep for late-joining readers (phm-ema-sim keeps 32)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--stall-at", o.stall_at_s, "stop phm-feature (SIGSTOP) this many s after the first write (0: never)");
  app.add_option("--stall-for", o.stall_for_s, "seconds the service stays stopped");
  app.add_option("--stall-service", o.stall_service, "the service stopped by --stall-at (default phm-feature)");
  app.add_option("--latency-csv", o.latency_csv, "write each window's publication time and stage latencies (CSV)");
  PHM_CLI_PARSE(app, argc, argv);
  return service::guarded_main("phm-pipeline-bench", [&] {
    service::load_config(params, o.common);
    service::setup_logging("phm-pipeline-bench", o.common.log_level);
    std::vector<Recorded> life;
    if (auto l = load(o.record, o.life)) {
      life = std::move(*l);
    } else {
      const auto t0 = Clock::now();
      life = record_life(o.life, 1);
      save(o.record, life);
      spdlog::info("recorded {} windows in {:.1f} s into {}", life.size(),
                   std::chrono::duration<double>(Clock::now() - t0).count(), o.record);
    }
    const std::size_t samples = life.front().ch[0].size();
    const std::filesystem::path scratch = std::filesystem::temp_directory_path() /
                                          ("phm-pipeline-bench-" + std::to_string(getpid()));
    std::filesystem::create_directories(scratch);
    std::vector<std::string> services{"phm-feature"};
    if (o.stage == "chain") services = {"phm-feature", "phm-anomaly", "phm-prognostics"};
    if (o.stall_at_s > 0.0 && std::find(services.begin(), services.end(), o.stall_service) == services.end()) {
      throw service::ConfigError("--stall-service: '" + o.stall_service + "' is not run by this stage");
    }
    // --feature-config, --anomaly-config, --prognostics-config: each service's --config, when given.
    const std::map<std::string, std::string> service_configs{{"phm-feature", o.feature_config},
                                                             {"phm-anomaly", o.anomaly_config},
                                                             {"phm-prognostics", o.prognostics_config}};
    std::map<std::string, pid_t> pids;
    for (const std::string& s : services) {
      std::filesystem::create_directories(scratch / s);
      std::vector<std::string> argv{o.bin + "/" + s,
                                    "--domain",
                                    std::to_string(o.common.domain),
                                    "--dds-config",
                                    o.common.dds_config,
                                    "--instance",
                                    "bench",
                                    "--state-dir",
                                    (scratch / s).string(),
                                    "--log-level",
                                    "warn"};
      if (const std::string& c = service_configs.at(s); !c.empty()) {
        argv.push_back("--config");
        argv.push_back(c);
      }
      pids[s] = spawn(argv, (scratch / (s + ".log")).string());
    }
    dds::Participant p(o.common.domain, service::service_dds_config(o.common));
    // One DDS writer per writing thread: threads sharing one writer take its lock in turn (two threads
    // on one writer gave no gain, docs/history/performance-pipeline.md); with a writer each they can write
    // in parallel.
    // Each keeps --replay-depth windows per actuator for late joiners (1: the bench writes only once
    // every service matched). With phm-ema-sim's 32, one bench writer for 20 actuators holds 640 windows
    // (115 MB) and each write takes fresh memory from the OS: half the bench's CPU per window
    // (docs/history/performance-pipeline.md, "Eighth pass").
    std::vector<std::unique_ptr<dds::Publisher<phm_PhaseCurrentWindow>>> writers;
    for (std::size_t w = 0; w < o.writers; ++w)
      writers.push_back(
          std::make_unique<dds::Publisher<phm_PhaseCurrentWindow>>(p, dds::qos::stream_writer(o.replay_depth)));
    auto all_writers_matched = [&] {
      for (const auto& w : writers)
        if (w->writer().matched_readers() < 1) return false;
      return true;
    };
    dds::Subscription<phm_FeatureSample> features(p);
    dds::Subscription<phm_AnomalyStatus> anomaly(p);
    dds::Subscription<phm_RulEstimate> rul(p);
    const auto match_deadline = Clock::now() + 30s;
    while (!all_writers_matched() || features.reader().matched_writers() < 1 ||
           (o.stage == "chain" && (anomaly.reader().matched_writers() < 1 || rul.reader().matched_writers() < 1))) {
      if (Clock::now() > match_deadline) throw std::runtime_error("the services did not match within 30 s");
      std::this_thread::sleep_for(20ms);
    }
    std::this_thread::sleep_for(500ms);
    std::map<std::string, ProcStat> cpu0;
    for (const auto& [s, pid] : pids) cpu0[s] = proc_stat(pid);
    const ProcStat bench0 = proc_stat(getpid());  // the writers' CPU competes with the services'

    const std::size_t total = o.actuators * life.size();
    // Publication time per (actuator index, window index): test id = window index + 1.
    std::vector<Clock::time_point> published(total);
    std::vector<dds_time_t> published_ts(total);  // the same moment on the DDS clock (source timestamps)
    std::vector<std::string> ids;
    for (std::size_t a = 0; a < o.actuators; ++a) ids.push_back("bench_" + std::to_string(a));
    std::map<std::string, std::size_t> index;
    for (std::size_t a = 0; a < ids.size(); ++a) index[ids[a]] = a;
    std::atomic<bool> done_publishing{false};
    Clock::time_point t_start = Clock::now();
    Clock::time_point t_published{};
    // --writers N: N threads write, thread w the actuators a = w (mod N), each in test order, so every
    // actuator's windows still arrive in order. The rate, when given, is the total over the threads.
    std::atomic<std::size_t> writers_done{0};
    t_start = Clock::now();
    auto write_share = [&](std::size_t w) {
      dds::Publisher<phm_PhaseCurrentWindow>& windows = *writers[w];
      std::size_t n = 0;
      for (std::size_t k = 0; k < life.size(); ++k) {
        for (std::size_t a = 0; a < o.actuators; ++a, ++n) {
          if (a % o.writers != w) continue;
          if (o.rate > 0.0) {
            std::this_thread::sleep_until(t_start +
                                          std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(static_cast<double>(n) / o.rate)));
          }
          phm_PhaseCurrentWindow s{};
          idl::set_string(s.actuator_id, ids[a]);
          idl::set_string(s.surface_id, "bench_surface");
          s.test_id = k + 1;
          s.flight_hours = life[k].flight_hours;
          s.sample_rate_hz = 10000.0;
          s.role = phm_ROLE_MONITORED;
          const auto seqs = idl::window_sequences(s);
          for (int c = 0; c < 9; ++c) idl::borrow_sequence(*seqs[c], life[k].ch[c]);
          published[a * life.size() + k] = Clock::now();
          published_ts[a * life.size() + k] = dds_time();
          for (;;) {
            try {
              windows.write(s);
              break;
            } catch (const dds::DdsError& e) {
              if (e.code() != DDS_RETCODE_TIMEOUT) throw;
            }
          }
        }
      }
      if (writers_done.fetch_add(1) + 1 == o.writers) {
        t_published = Clock::now();
        done_publishing = true;
      }
    };
    std::vector<std::thread> publishers;
    for (std::size_t w = 0; w < o.writers; ++w) publishers.emplace_back(write_share, w);

    // A stalled consumer: phm-feature stopped while the writer goes on (docs/reliability.md, "Memory
    // under the flood": the bounded reader holds the writer back instead of growing).
    std::thread staller;
    if (o.stall_at_s > 0.0) {
      staller = std::thread([&] {
        std::this_thread::sleep_for(std::chrono::duration<double>(o.stall_at_s));
        kill(pids.at(o.stall_service), SIGSTOP);
        std::this_thread::sleep_for(std::chrono::duration<double>(o.stall_for_s));
        kill(pids.at(o.stall_service), SIGCONT);
      });
    }
    struct Stage {
      std::vector<double> latency_ms;
      std::map<std::size_t, double> by_window;  // window index -> latency of its first arrival
      std::vector<double> pub_latency_ms;       // to the output's publication (its source timestamp)
      std::map<std::size_t, double> pub_by_window;
      Clock::time_point last{};
      std::size_t count = 0;
    };
    Stage fs, as, rs;
    uint64_t rul_first_test = 0;
    // The first estimate of an actuator initialises its particle filter on the whole history: its
    // latency is reported apart from the others'.
    std::vector<bool> had_rul(o.actuators, false);
    std::vector<double> rul_first_ms, rul_later_ms, rul_first_pub_ms, rul_later_pub_ms;
    auto arrive = [&](Stage& st, const char* actuator, uint64_t test_id, dds_time_t source_ts) {
      const auto now = Clock::now();
      const auto it = index.find(actuator);
      if (it == index.end() || test_id == 0 || test_id > life.size()) return;
      if (&st == &rs && rul_first_test == 0) rul_first_test = test_id;
      const std::size_t w = it->second * life.size() + test_id - 1;
      const double ms = std::chrono::duration<double, std::milli>(now - published[w]).count();
      const double pub_ms = static_cast<double>(source_ts - published_ts[w]) * 1e-6;
      if (&st == &rs) {
        (had_rul[it->second] ? rul_later_ms : rul_first_ms).push_back(ms);
        (had_rul[it->second] ? rul_later_pub_ms : rul_first_pub_ms).push_back(pub_ms);
        had_rul[it->second] = true;
      }
      st.latency_ms.push_back(ms);
      st.by_window.emplace(w, ms);
      st.pub_latency_ms.push_back(pub_ms);
      st.pub_by_window.emplace(w, pub_ms);
      st.last = now;
      ++st.count;
    };
    dds::WaitSet ws(p);
    ws.attach(features.condition(), 1);
    ws.attach(anomaly.condition(), 2);
    ws.attach(rul.condition(), 3);
    const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
    auto quiet_since = Clock::now();
    while (Clock::now() < deadline && !signals.received()) {
      ws.wait(100ms);
      const std::size_t before = fs.count + as.count + rs.count;
      features.reader().take_each([&](const phm_FeatureSample& s, const dds_sample_info_t& i) {
        arrive(fs, s.actuator_id, s.test_id, i.source_timestamp);
      });
      anomaly.reader().take_each([&](const phm_AnomalyStatus& s, const dds_sample_info_t& i) {
        arrive(as, s.actuator_id, s.test_id, i.source_timestamp);
      });
      rul.reader().take_each([&](const phm_RulEstimate& s, const dds_sample_info_t& i) {
        arrive(rs, s.actuator_id, s.test_id, i.source_timestamp);
      });
      if (fs.count + as.count + rs.count != before) quiet_since = Clock::now();
      const bool outputs_done = fs.count >= total && (o.stage == "feature" || as.count >= total);
      if (done_publishing && outputs_done && Clock::now() - quiet_since > 2s) break;
    }
    for (std::thread& t : publishers) t.join();
    if (staller.joinable()) staller.join();
    std::map<std::string, ProcStat> cpu1;
    for (const auto& [s, pid] : pids) cpu1[s] = proc_stat(pid);
    const ProcStat bench1 = proc_stat(getpid());
    for (const auto& [s, pid] : pids) {
      kill(pid, SIGTERM);
      int st = 0;
      waitpid(pid, &st, 0);
    }
    std::filesystem::remove_all(scratch);

    auto rate_of = [&](const Stage& st) {
      const double s = std::chrono::duration<double>(st.last - t_start).count();
      return s > 0 ? static_cast<double>(st.count) / s : 0.0;
    };
    nlohmann::json j;
    j["stage"] = o.stage;
    j["actuators"] = o.actuators;
    j["life_windows"] = life.size();
    j["windows"] = total;
    j["samples_per_channel"] = samples;
    j["window_bytes"] = 9 * samples * sizeof(float);
    j["offered_rate"] = o.rate;
    j["writers"] = o.writers;
    j["replay_depth"] = o.replay_depth;
    for (const auto& [s, c] : service_configs) {
      if (!c.empty()) j[s.substr(4) + "_config"] = c;  // feature_config, anomaly_config, prognostics_config
    }
    if (o.stall_at_s > 0.0)
      j["stall"] = {{"service", o.stall_service}, {"at_s", o.stall_at_s}, {"for_s", o.stall_for_s}};
    j["rul_first_test_id"] = rul_first_test;
    // The whole chain: every window through every stage, from the first write to the last output.
    {
      Clock::time_point last = fs.last;
      if (o.stage == "chain") last = std::max({fs.last, as.last, rs.last});
      const double s = std::chrono::duration<double>(last - t_start).count();
      j["end_to_end_windows_per_s"] = s > 0 ? static_cast<double>(total) / s : 0.0;
      j["publish_s"] = std::chrono::duration<double>(t_published - t_start).count();
    }
    for (auto [name, st] : {std::pair<const char*, Stage*>{"feature", &fs}, {"anomaly", &as}, {"rul", &rs}}) {
      if (o.stage == "feature" && std::string(name) != "feature") continue;
      j[name] = {{"count", st->count},
                 {"per_s", rate_of(*st)},
                 {"latency_p50_ms", percentile(st->latency_ms, 0.50)},
                 {"latency_p99_ms", percentile(st->latency_ms, 0.99)},
                 {"published_latency_p50_ms", percentile(st->pub_latency_ms, 0.50)},
                 {"published_latency_p99_ms", percentile(st->pub_latency_ms, 0.99)}};
    }
    if (o.stage == "chain") {
      // Where the time goes, per window: from its feature to its status (phm-anomaly's hop) and from
      // its status to its estimate (phm-prognostics' hop), on the bench's one clock.
      auto hop = [&](const std::map<std::size_t, double>& from, const std::map<std::size_t, double>& to) {
        std::vector<double> d;
        for (const auto& [w, ms] : to) {
          const auto f = from.find(w);
          if (f != from.end()) d.push_back(ms - f->second);
        }
        return nlohmann::json{{"p50_ms", percentile(d, 0.50)},
                              {"p99_ms", percentile(d, 0.99)},
                              {"max_ms", percentile(d, 1.0)}};
      };
      j["hops"]["feature_to_anomaly"] = hop(fs.by_window, as.by_window);
      j["hops"]["anomaly_to_rul"] = hop(as.by_window, rs.by_window);
      // The same between publications (source timestamps): each service's own hop, from its input's
      // publication to its output's.
      j["published_hops"]["feature_to_anomaly"] = hop(fs.pub_by_window, as.pub_by_window);
      j["published_hops"]["anomaly_to_rul"] = hop(as.pub_by_window, rs.pub_by_window);
      j["rul"]["first_estimate_latency_p50_ms"] = percentile(rul_first_ms, 0.50);
      j["rul"]["first_estimate_latency_max_ms"] = percentile(rul_first_ms, 1.0);
      j["rul"]["later_estimates_latency_p99_ms"] = percentile(rul_later_ms, 0.99);
      j["rul"]["first_estimate_published_latency_p50_ms"] = percentile(rul_first_pub_ms, 0.50);
      j["rul"]["first_estimate_published_latency_max_ms"] = percentile(rul_first_pub_ms, 1.0);
      j["rul"]["later_estimates_published_latency_p99_ms"] = percentile(rul_later_pub_ms, 0.99);
    }
    for (const auto& [s, pid] : pids) {
      j["services"][s] = {{"cpu_s", cpu1[s].cpu_s - cpu0[s].cpu_s},
                          {"cpu_ms_per_window", 1e3 * (cpu1[s].cpu_s - cpu0[s].cpu_s) / static_cast<double>(total)},
                          {"minor_faults_per_window",
                           (cpu1[s].minor_faults - cpu0[s].minor_faults) / static_cast<double>(total)},
                          {"vm_hwm_kb", cpu1[s].hwm_kb}};
    }
    // The bench itself (its writer threads and its receiving loop), on the same 2 cores.
    j["bench"] = {{"cpu_s", bench1.cpu_s - bench0.cpu_s},
                  {"cpu_ms_per_window", 1e3 * (bench1.cpu_s - bench0.cpu_s) / static_cast<double>(total)},
                  {"minor_faults_per_window",
                   (bench1.minor_faults - bench0.minor_faults) / static_cast<double>(total)}};
    if (!o.latency_csv.empty()) {
      // Where in the run the slow windows were (periodic stalls, bursts): one row per window.
      std::ofstream csv(o.latency_csv);
      // *_ms: to the bench's reception; *_pub_ms: to the output's publication (source timestamp).
      csv << "actuator,test_id,written_s,feature_ms,anomaly_ms,rul_ms,feature_pub_ms,anomaly_pub_ms,rul_pub_ms\n";
      auto cell = [](const std::map<std::size_t, double>& m, std::size_t w) {
        const auto it = m.find(w);
        return it == m.end() ? std::string() : std::to_string(it->second);
      };
      for (std::size_t w = 0; w < total; ++w) {
        csv << w / life.size() << ',' << w % life.size() + 1 << ','
            << std::chrono::duration<double>(published[w] - t_start).count() << ',' << cell(fs.by_window, w) << ','
            << cell(as.by_window, w) << ',' << cell(rs.by_window, w) << ',' << cell(fs.pub_by_window, w) << ','
            << cell(as.pub_by_window, w) << ',' << cell(rs.pub_by_window, w) << '\n';
      }
    }
    std::cout << j.dump(2) << std::endl;
    if (!o.json_file.empty()) std::ofstream(o.json_file) << j.dump(2) << '\n';
    const bool complete = fs.count == total && (o.stage == "feature" || as.count == total);
    if (!complete)
      spdlog::error("outputs missing: features {} / {}, anomaly {} / {}", fs.count, total, as.count, total);
    return complete ? 0 : 1;
  });
}
