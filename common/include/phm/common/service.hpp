// service.hpp: the skeleton every phm executable shares.
//
// A service is a class whose constructor does the wiring (ROS 2 style) around a ServiceRuntime:
// the runtime owns the participant, the waitset, the shutdown guard condition and the ServiceStatus
// heartbeat, and runs the one loop of the process. Shutdown: SIGINT/SIGTERM are blocked in every
// thread (ShutdownSignals must be created before any other thread exists) and a signal thread
// (signalfd) triggers the waitset's guard condition, so no DDS call happens in a signal handler and the loop
// wakes at once. systemd integration (Type=notify): READY=1 once ready() is called, WATCHDOG=1
// from the loop, STOPPING=1 on shutdown. Exit codes: 0 ok, 1 runtime failure, 78 configuration.
#pragma once

#include "phm/common/dds.hpp"
#include "phm/common/parameters.hpp"
#include "phm/common/state_store.hpp"
#include "phm/common/topics.hpp"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

namespace phm::service {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitConfig = 78;    // EX_CONFIG; systemd units set RestartPreventExitStatus=78
inline constexpr int kExitHeldBack = 75;  // EX_TEMPFAIL: an output held back too long; restart (publish_output)

// Options every executable takes.
struct CommonOptions {
  uint32_t domain = 0;
  std::string config_file;  // JSON service configuration (keys per docs/services/<name>.md)
  std::string dds_config;   // Cyclone XML; empty: CYCLONEDDS_URI or Cyclone's defaults
  std::string log_level = "info";
  std::string instance;  // instance name on the bus; default: hostname
  double heartbeat_period_s = 1.0;
  // How long an output may stay held back by a reader before the service exits kExitHeldBack so that
  // its supervisor restarts it (publish_output); 0: wait for ever.
  double max_held_back_s = 120.0;
  // KiB of unacknowledged samples each DDS writer of the process may hold before a write waits
  // (Cyclone's Internal/Watermarks/WhcHigh, fixed, not adaptive); 0: Cyclone's own adaptive default
  // (30 kB, grown when a write finds it reached, up to 500 kB). See service_dds_config.
  uint32_t max_unacked_kib = 16384;
  // Cyclone's Internal/WriteBatch: a write queues its message and the writer sends at a flush
  // (dds::Writer::write flushes; write_queued does not). Set by a service that publishes a batch of
  // outputs per input batch (phm-feature), not a command-line option.
  bool write_batch = false;
};

// Declares the parameters every executable takes (domain, dds_config, log_level, instance, heartbeat_s,
// max_held_back_s, max_unacked_kib) into `p`, and adds --config to `app`. Then the executable declares its
// own and calls p.add_to(app).
void add_common_options(CLI::App& app, Parameters& p, CommonOptions& options);

// Parses the command line: --help exits 0, a command-line error is a configuration error (78, so
// systemd does not restart a unit with a typo in its arguments).
#define PHM_CLI_PARSE(app, argc, argv)                    \
  try {                                                   \
    (app).parse((argc), (argv));                          \
  } catch (const CLI::ParseError& e) {                    \
    const int cli_rc = (app).exit(e);                     \
    return cli_rc == 0 ? 0 : ::phm::service::kExitConfig; \
  }

// The Cyclone configuration the process's domain is created with: --dds-config (or CYCLONEDDS_URI)
// followed by a fragment that sets every writer's history of unacknowledged samples to
// max_unacked_kib, fixed. With Cyclone 0.10 a write that waits for acknowledgements while a bounded
// reader of the same process is full never ends: that reader stops the receive thread, which is the
// thread that would process the acknowledgements (docs/reliability.md, "Bounded readers"). Cyclone's
// default high-water mark starts at 30 kB (about 300 features) and grows only when a write finds it
// reached (a write that still finds it reached waits), up to 500 kB;
// a writer that may hold 16 MiB does not wait while its consumers are merely slower than it for a
// while, so the loop keeps taking its input and the receive thread keeps running. Memory stays bounded
// by that figure. Empty when there is nothing to set (no configuration and max_unacked_kib 0).
std::string service_dds_config(const CommonOptions& options);

// Reads the JSON configuration file named by --config (none: an empty object) and then the command line
// into the declared parameters (Parameters::apply), and makes a dds_config path a file:// URI.
// Throws ConfigError.
void load_config(Parameters& p, CommonOptions& options);

// Sets up spdlog (stderr, with the service name) at the given level; ConfigError on a bad level.
void setup_logging(const std::string& service, const std::string& level);

// Blocks SIGINT, SIGTERM, SIGUSR1 and SIGUSR2 in the calling thread (and so in every thread created
// after it) and takes them on a thread of its own, from a signalfd. SIGINT and SIGTERM stop the
// service; the user signals mean nothing to it and are logged and ignored. The thread is woken for
// the destructor through an eventfd of its own, which nothing outside the process can write, so no
// outside signal can end it. Create it first thing in main. Throws std::system_error when the
// descriptors cannot be made.
class ShutdownSignals {
 public:
  // While it lives, the callback given to on_signal may be called; its destructor waits for a call in
  // progress to end, and none follows. A member of the subscriber, declared after everything the
  // callback touches.
  class [[nodiscard]] Subscription {
   public:
    Subscription(Subscription&& other) noexcept : owner_(std::exchange(other.owner_, nullptr)) {}
    Subscription& operator=(Subscription&&) = delete;
    Subscription(const Subscription&) = delete;
    ~Subscription();

   private:
    friend class ShutdownSignals;
    explicit Subscription(ShutdownSignals* owner) : owner_(owner) {}
    ShutdownSignals* owner_;
  };

  ShutdownSignals();
  ~ShutdownSignals();
  ShutdownSignals(const ShutdownSignals&) = delete;
  ShutdownSignals& operator=(const ShutdownSignals&) = delete;

  // `fn(signal)` is called once, on the signal thread, for the first SIGINT or SIGTERM: when it
  // arrives, or here at once if it came before. One subscription at a time; `fn` must not subscribe.
  Subscription on_signal(std::function<void(int)> fn);
  bool received() const noexcept { return received_.load(); }

 private:
  void loop();
  void unsubscribe() noexcept;
  int signal_fd_ = -1;
  int wake_fd_ = -1;
  std::mutex mutex_;  // guards the three below and every call of the callback
  std::function<void(int)> callback_;
  int signal_ = 0;          // the first stop signal, 0 before it
  bool delivered_ = false;  // the callback has been called for it
  std::atomic<bool> received_{false};
  std::thread thread_;
};

// Counts a service's input and output, published in its heartbeat.
struct Counters {
  uint64_t received = 0;
  uint64_t rejected = 0;
  uint64_t published = 0;
  std::string last_rejection;
};

// Logs at most `burst` messages per `period` per key, then a summary of how many were suppressed.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::size_t burst = 5, std::chrono::seconds period = std::chrono::seconds(10))
      : burst_(burst), period_(period) {}
  void warn(const std::string& key, const std::string& message);

 private:
  struct Bucket {
    std::chrono::steady_clock::time_point start{};
    std::size_t count = 0;
    std::size_t suppressed = 0;
  };
  std::size_t burst_;
  std::chrono::seconds period_;
  std::map<std::string, Bucket> buckets_;
};

class ServiceRuntime {
 public:
  using Handler = std::function<void()>;

  ServiceRuntime(std::string service, const CommonOptions& options, ShutdownSignals& signals);
  ~ServiceRuntime();
  ServiceRuntime(const ServiceRuntime&) = delete;
  ServiceRuntime& operator=(const ServiceRuntime&) = delete;

  const dds::Participant& participant() const { return participant_; }
  const std::string& service() const { return service_; }
  const std::string& instance() const { return instance_; }
  uint32_t domain() const noexcept { return options_.domain; }

  // Runs `handler` on the loop thread whenever `condition` triggers (a ReadCondition, typically).
  void on_trigger(dds_entity_t condition, Handler handler);
  // Runs `fn` on the loop thread every `period` (timers for sequencers, simulators, watchers).
  void every(std::chrono::milliseconds period, Handler fn);

  Counters& counters() { return counters_; }
  void count_received() { ++counters_.received; }
  void count_published() { ++counters_.published; }
  void count_rejected(const std::string& reason);

  // The service has joined the bus and restored its state: lifecycle ACTIVE, READY=1.
  void ready();
  // Runs the loop until a shutdown signal or request_stop(); returns the exit code.
  int run();
  // Ends the loop from the loop thread (or any thread) with this exit code.
  void request_stop(int exit_code = kExitOk);
  bool stopping() const noexcept { return stop_requested_.load(); }
  double max_held_back_s() const noexcept { return options_.max_held_back_s; }

  void publish_status();
  // WATCHDOG=1 to systemd now (for a handler that legitimately waits longer than the loop would).
  void notify_watchdog();

 private:
  std::string service_;
  std::string instance_;
  CommonOptions options_;
  dds::Participant participant_;
  dds::Topic<phm_ServiceStatus> status_topic_;
  dds::Writer<phm_ServiceStatus> status_writer_;
  dds::GuardCondition stop_guard_;
  dds::WaitSet waitset_;
  std::vector<Handler> handlers_;  // index = attach tag - 1 (tag 0 is the stop guard)
  struct Timer {
    std::chrono::milliseconds period;
    std::chrono::steady_clock::time_point next;
    Handler fn;
  };
  std::vector<Timer> timers_;
  Counters counters_;
  phm_LifecycleState state_ = phm_UNCONFIGURED;
  std::chrono::steady_clock::time_point started_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<int> exit_code_{kExitOk};
  uint64_t watchdog_usec_ = 0;
  ShutdownSignals::Subscription signal_subscription_;  // last: see the constructor
};

// A state row the service cannot read back at start-up (`why`: the parse or validation error) is
// quarantined instead of ending the process (which its supervisor would restart into the same row):
// logged at error level naming the actuator (`key`), counted as a rejection "corrupt_state: ..." in the
// heartbeat, and moved to the store's quarantine table (StateStore::quarantine). The service goes on
// without that actuator's history.
void quarantine_state_row(ServiceRuntime& rt, state::StateStore& store, std::string_view ns, const std::string& key,
                          const std::string& why);

// Logs why and ends the process with kExitHeldBack at once (_exit: no destructors, which could wait for
// the very Cyclone thread that is stuck). What was published and not yet recorded comes back after the
// restart, as after a SIGKILL (publish, then record).
[[noreturn]] void exit_held_back(const char* topic, double held_s, double limit_s);

// Writes one output sample of a processing service. A reliable KEEP_ALL write blocks while the
// writer's history of unacknowledged samples is full (a reader that cannot keep up or cannot be
// reached, e.g. a link down) and gives up after the writer's max_blocking_time with a time-out. The output must not be lost and the service must not die
// of a slow consumer, so a time-out is retried until the reader makes room (or goes away), with the
// heartbeat and the systemd watchdog kept up meanwhile; only a stopping service gives up (rethrows).
// The writer waits only once a consumer lags by more than --max-unacked-kib (service_dds_config).
// A hold-back longer than max_held_back_s (--max-held-back) ends the process for a restart: with
// Cyclone 0.10 a full bounded reader of this same process stops its receive thread, and with it the
// acknowledgements this write waits for, so that wait would never end (docs/reliability.md, "Bounded
// readers, and why the writers do not wait"). A restart recovers: the inputs are re-delivered, the
// outputs republished identically.
// `queued`: the write does not send (dds::Writer::write_queued); the caller flushes the publisher
// after its batch of outputs.
template <typename T>
void publish_output(ServiceRuntime& rt, dds::Publisher<T>& pub, const T& sample, bool queued = false) {
  const auto first = std::chrono::steady_clock::now();
  for (unsigned attempt = 1;; ++attempt) {
    try {
      if (queued) {
        pub.write_queued(sample);
      } else {
        pub.write(sample);
      }
      return;
    } catch (const dds::DdsError& e) {
      if (e.code() != DDS_RETCODE_TIMEOUT || rt.stopping()) throw;
      const double held_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
      if (rt.max_held_back_s() > 0.0 && held_s >= rt.max_held_back_s()) {
        exit_held_back(dds::TopicTraits<T>::kName, held_s, rt.max_held_back_s());
      }
      if (attempt == 1 || attempt % 16 == 0) {
        spdlog::warn("{}: a reader holds the writer back (attempt {}), retrying", dds::TopicTraits<T>::kName, attempt);
      }
      rt.publish_status();
      rt.notify_watchdog();
    }
  }
}

// Runs a service's main body with the project's error policy: ConfigError → 78, DdsError and any
// other exception → 1, each logged once. `body` returns the exit code.
int guarded_main(const std::string& service, const std::function<int()>& body);

// A service's configuration read from `config` through the same declarations and rules as node_main (for
// tools that run a service's rules in-process, such as phm-eval); the common keys are allowed and dropped.
// Config::finish, with the common options when it takes them.
template <typename Config>
void finish_config(Config& config, const Parameters& params, CommonOptions& common) {
  if constexpr (requires { config.finish(params, common); }) {
    config.finish(params, common);
  } else {
    config.finish(params);
  }
}

template <typename Config>
Config config_from_json(const std::string& service, const nlohmann::json& config) {
  Config out;
  CommonOptions common;
  Parameters params(service);
  CLI::App app;
  add_common_options(app, params, common);
  out.declare(params);
  params.apply(config);
  finish_config(out, params, common);
  return out;
}

// node_main's part after the command line was parsed (for an executable that also has subcommands).
template <typename Node, typename Config>
int run_node(const std::string& service, ShutdownSignals& signals, Parameters& params, CommonOptions& common,
             Config& config) {
  if (params.keys_requested()) {
    std::fputs(params.key_table().c_str(), stdout);
    return kExitOk;
  }
  return guarded_main(service, [&] {
    load_config(params, common);
    setup_logging(service, common.log_level);
    finish_config(config, params, common);
    if constexpr (requires { Node::adjust_common(common); })
      Node::adjust_common(common);  // what the node needs of the bus
    ServiceRuntime rt(service, common, signals);
    Node node(rt, std::move(config));
    rt.ready();
    return rt.run();
  });
}

// The whole main of a service on the bus. `Config` declares its parameters and completes itself once they
// are read:
//   void declare(Parameters&);                       // every key, once
//   void finish(const Parameters&, CommonOptions&);  // cross-key rules, files it names; throws ConfigError
//                                                    // (or finish(const Parameters&): a core's configuration)
// and `Node(ServiceRuntime&, Config)` does the wiring. --config-keys prints the key table and exits 0.
template <typename Node, typename Config = typename Node::Config>
int node_main(const std::string& service, const std::string& description, int argc, char** argv) {
  ShutdownSignals signals;  // first: before any other thread exists
  CommonOptions common;
  Config config;
  Parameters params(service);
  CLI::App app{description};
  add_common_options(app, params, common);
  config.declare(params);
  params.add_to(app);
  PHM_CLI_PARSE(app, argc, argv);
  return run_node<Node>(service, signals, params, common, config);
}

}  // namespace phm::service
