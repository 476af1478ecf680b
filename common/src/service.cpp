// service.cpp: the shared service skeleton (see service.hpp).
#include "phm/common/service.hpp"

#include "phm/common/idl_util.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <systemd/sd-daemon.h>

#include <poll.h>
#include <pthread.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

namespace phm::service {

void add_common_options(CLI::App& app, Parameters& p, CommonOptions& options) {
  app.add_option("--config", options.config_file, "JSON configuration file (its keys: --config-keys)");
  p.add("domain", options.domain, "DDS domain id").range(0u, 232u);
  p.add("dds_config", options.dds_config,
        "Cyclone DDS XML configuration: a file, a file:// URI or XML text (\"\": CYCLONEDDS_URI)");
  p.add("log_level", options.log_level, "log level")
      .choices({"trace", "debug", "info", "warn", "error", "critical", "off"});
  p.add("instance", options.instance, "instance name on the bus (\"\": the service's default, the host name)")
      .check(
          [](const std::string& s) -> std::optional<std::string> {
            if (s.size() >= 64) return "must be at most 63 characters";
            return std::nullopt;
          },
          "at most 63 characters");
  p.add("heartbeat_s", options.heartbeat_period_s, "period of the ServiceStatus heartbeat, s")
      .range(0.05, 60.0)
      .flag("--heartbeat");
  p.add("max_held_back_s", options.max_held_back_s,
        "seconds an output may stay held back by a reader before the service exits 75 to be restarted (0: never)")
      .range(0.0, 1e9)
      .flag("--max-held-back");
  p.add("max_unacked_kib", options.max_unacked_kib,
        "KiB of unacknowledged samples a writer may hold before a write waits (0: Cyclone's adaptive default)")
      .range(0u, 4194304u);
}

std::string service_dds_config(const CommonOptions& options) {
  std::string base = options.dds_config;
  if (base.empty()) {
    if (const char* env = std::getenv("CYCLONEDDS_URI")) base = env;
  }
  if (options.max_unacked_kib == 0 && !options.write_batch) return base;
  std::string internal;
  if (options.max_unacked_kib > 0) {
    const std::string kib = std::to_string(options.max_unacked_kib) + "KiB";
    internal += "<Watermarks><WhcHigh>" + kib + "</WhcHigh><WhcHighInit>" + kib +
                "</WhcHighInit><WhcAdaptive>false</WhcAdaptive></Watermarks>";
  }
  if (options.write_batch) internal += "<WriteBatch>true</WriteBatch>";
  const std::string fragment = "<Internal>" + internal + "</Internal>";
  return base.empty() ? fragment : base + "," + fragment;
}

void exit_held_back(const char* topic, double held_s, double limit_s) {
  spdlog::critical(
      "{}: a reader has held the writer back for {:.1f} s (--max-held-back {:.1f} s): exiting {} to be "
      "restarted. A consumer lags by more than the writer's history (--max-unacked-kib), and a full "
      "bounded reader of this process stops Cyclone's receive thread, and with it the "
      "acknowledgements this writer waits for (docs/reliability.md)",
      topic, held_s, limit_s, kExitHeldBack);
  spdlog::shutdown();
  std::fflush(nullptr);
  _exit(kExitHeldBack);
}

void load_config(Parameters& p, CommonOptions& options) {
  nlohmann::json config = nlohmann::json::object();
  if (!options.config_file.empty()) {
    std::ifstream in(options.config_file);
    if (!in) throw ConfigError("cannot open configuration file '" + options.config_file + "'");
    try {
      config = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
      throw ConfigError("configuration file '" + options.config_file + "': " + e.what());
    }
    if (!config.is_object()) throw ConfigError("configuration file '" + options.config_file + "' is not a JSON object");
  }
  p.apply(config, options.config_file);
  if (!options.dds_config.empty() && options.dds_config.find('<') == std::string::npos &&
      options.dds_config.rfind("file://", 0) != 0) {
    if (!std::ifstream(options.dds_config))
      throw ConfigError("cannot open DDS configuration '" + options.dds_config + "'");
    options.dds_config = "file://" + options.dds_config;
  }
}

namespace {
// Held while the default logger is replaced and while the signal thread logs: that thread is started
// before logging is set up (ShutdownSignals comes first in main), and spdlog reads its default logger
// without a lock, so without this the two race (ThreadSanitizer found it in phm-feature). Every other
// thread is started after setup_logging.
std::mutex& default_logger_mutex() {
  static std::mutex m;
  return m;
}

// The process's default logger: stderr, with the service's name (replacing one of that name).
std::shared_ptr<spdlog::logger> install_stderr_logger(const std::string& service) {
  std::lock_guard lock(default_logger_mutex());
  spdlog::drop(service);
  auto logger = spdlog::stderr_color_mt(service);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %n[%P] %^%l%$: %v");
  spdlog::set_default_logger(logger);
  return logger;
}
}  // namespace

void setup_logging(const std::string& service, const std::string& level) {
  const spdlog::level::level_enum lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") throw ConfigError("unknown log level '" + level + "'");
  install_stderr_logger(service)->set_level(lvl);  // the level is an atomic of the logger
}

// --- ShutdownSignals ---------------------------------------------------------------------------

namespace {
// The signals the thread takes: the two that stop the service, and the two user signals, which mean
// nothing to a phm service and are logged and ignored (their default action would end the process).
sigset_t taken_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);
  sigaddset(&set, SIGUSR2);
  return set;
}

int checked_fd(int fd, const char* what) {
  if (fd < 0) throw std::system_error(errno, std::generic_category(), what);
  return fd;
}
}  // namespace

ShutdownSignals::ShutdownSignals() {
  const sigset_t set = taken_set();
  if (const int rc = pthread_sigmask(SIG_BLOCK, &set, nullptr); rc != 0) {
    throw std::system_error(rc, std::generic_category(), "pthread_sigmask");
  }
  signal_fd_ = checked_fd(signalfd(-1, &set, SFD_CLOEXEC), "signalfd");
  try {
    wake_fd_ = checked_fd(eventfd(0, EFD_CLOEXEC), "eventfd");
    thread_ = std::thread([this] { loop(); });
  } catch (...) {
    if (wake_fd_ >= 0) close(wake_fd_);
    close(signal_fd_);
    throw;
  }
}

ShutdownSignals::~ShutdownSignals() {
  const uint64_t one = 1;
  while (write(wake_fd_, &one, sizeof one) < 0 && errno == EINTR) {
  }
  thread_.join();
  close(wake_fd_);
  close(signal_fd_);
}

ShutdownSignals::Subscription ShutdownSignals::on_signal(std::function<void(int)> fn) {
  std::lock_guard lock(mutex_);
  assert(!callback_ && "one subscription at a time");
  callback_ = std::move(fn);
  // A signal that arrived before the subscription is delivered now, once.
  if (signal_ != 0 && !delivered_ && callback_) {
    delivered_ = true;
    callback_(signal_);
  }
  return Subscription(this);
}

void ShutdownSignals::unsubscribe() noexcept {
  std::lock_guard lock(mutex_);
  callback_ = nullptr;
}

ShutdownSignals::Subscription::~Subscription() {
  if (owner_ != nullptr) owner_->unsubscribe();
}

void ShutdownSignals::loop() {
  pollfd fds[2] = {{signal_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  for (;;) {
    if (poll(fds, 2, -1) < 0) continue;  // EINTR
    if (fds[1].revents != 0) return;     // the destructor: nobody outside the process can write it
    if ((fds[0].revents & POLLIN) == 0) continue;
    signalfd_siginfo info{};
    if (read(signal_fd_, &info, sizeof info) != static_cast<ssize_t>(sizeof info)) continue;
    const int sig = static_cast<int>(info.ssi_signo);
    if (sig != SIGINT && sig != SIGTERM) {
      std::lock_guard lock(default_logger_mutex());
      spdlog::info("signal {} from pid {} ignored (only SIGINT and SIGTERM stop the service)", sig, info.ssi_pid);
      continue;
    }
    std::lock_guard lock(mutex_);
    if (signal_ != 0) continue;  // the first signal counts
    signal_ = sig;
    received_ = true;
    if (callback_) {
      delivered_ = true;
      callback_(sig);
    }
  }
}

// --- RateLimitedLog ----------------------------------------------------------------------------

void RateLimitedLog::warn(const std::string& key, const std::string& message) {
  const auto now = std::chrono::steady_clock::now();
  Bucket& b = buckets_[key];
  if (now - b.start >= period_) {
    if (b.suppressed > 0) spdlog::warn("{} more '{}' messages suppressed", b.suppressed, key);
    b = Bucket{now, 0, 0};
  }
  if (b.count < burst_) {
    ++b.count;
    spdlog::warn("{}", message);
  } else {
    ++b.suppressed;
  }
}

// --- ServiceRuntime ----------------------------------------------------------------------------

namespace {
std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}
}  // namespace

ServiceRuntime::ServiceRuntime(std::string service, const CommonOptions& options, ShutdownSignals& signals)
    : service_(std::move(service)),
      instance_(options.instance.empty() ? host_name() : options.instance),
      options_(options),
      participant_(options.domain, service_dds_config(options)),
      status_topic_(participant_),
      status_writer_(participant_, status_topic_),
      stop_guard_(participant_),
      waitset_(participant_),
      started_(std::chrono::steady_clock::now()),
      // Last member: it ends first, before anything the callback touches, also when the body below
      // throws (members are then destroyed without the destructor's body running).
      signal_subscription_(signals.on_signal([this](int sig) {
        spdlog::info("signal {} received, shutting down", sig);
        request_stop(kExitOk);
      })) {
  if (instance_.size() >= phm_kMaxIdLength) throw ConfigError("instance name longer than 63 characters");
  waitset_.attach(stop_guard_.handle(), 0);
  if (sd_watchdog_enabled(0, &watchdog_usec_) <= 0) watchdog_usec_ = 0;
  state_ = phm_INACTIVE;
  publish_status();
}

ServiceRuntime::~ServiceRuntime() {
  state_ = phm_FINALIZED;
  try {
    publish_status();
    (void)status_writer_.wait_for_acks(std::chrono::milliseconds(200));
  } catch (const std::exception& e) {
    spdlog::debug("final status not published: {}", e.what());
  }
}

void ServiceRuntime::on_trigger(dds_entity_t condition, Handler handler) {
  handlers_.push_back(std::move(handler));
  waitset_.attach(condition, static_cast<dds_attach_t>(handlers_.size()));
}

void ServiceRuntime::every(std::chrono::milliseconds period, Handler fn) {
  timers_.push_back(Timer{period, std::chrono::steady_clock::now() + period, std::move(fn)});
}

void ServiceRuntime::count_rejected(const std::string& reason) {
  ++counters_.rejected;
  counters_.last_rejection = reason.substr(0, 255);
}

void ServiceRuntime::ready() {
  state_ = phm_ACTIVE;
  publish_status();
  sd_notify(0, "READY=1");
  spdlog::info("{} '{}' active on domain {}", service_, instance_, options_.domain);
}

void ServiceRuntime::request_stop(int exit_code) {
  exit_code_ = exit_code;
  if (!stop_requested_.exchange(true)) {
    try {
      stop_guard_.set(true);
    } catch (const std::exception&) {
      // The waitset is being torn down; the loop is not waiting any more.
    }
  }
}

void ServiceRuntime::publish_status() {
  phm_ServiceStatus s{};
  idl::set_string(s.service, service_);
  idl::set_string(s.instance, instance_);
  idl::set_string(s.host, host_name().substr(0, phm_kMaxIdLength - 1));
  s.state = state_;
  s.received = counters_.received;
  s.rejected = counters_.rejected;
  s.published = counters_.published;
  idl::set_string(s.last_rejection, counters_.last_rejection.substr(0, 255));
  s.pid = static_cast<uint32_t>(getpid());
  s.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  status_writer_.write(s);
}

void ServiceRuntime::notify_watchdog() {
  if (watchdog_usec_ > 0) sd_notify(0, "WATCHDOG=1");
}

int ServiceRuntime::run() {
  using clock = std::chrono::steady_clock;
  const auto heartbeat = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(options_.heartbeat_period_s));
  const auto watchdog = std::chrono::microseconds(watchdog_usec_ / 2);
  auto next_heartbeat = clock::now() + heartbeat;
  auto next_watchdog = clock::now();
  while (!stop_requested_.load()) {
    auto deadline = next_heartbeat;
    for (const Timer& t : timers_) deadline = std::min(deadline, t.next);
    if (watchdog_usec_ > 0) deadline = std::min(deadline, next_watchdog);
    const auto timeout = std::max<clock::duration>(deadline - clock::now(), clock::duration::zero());
    for (dds_attach_t tag : waitset_.wait(timeout)) {
      if (tag == 0 || stop_requested_.load()) break;
      handlers_.at(static_cast<std::size_t>(tag - 1))();
    }
    if (stop_requested_.load()) break;
    const auto now = clock::now();
    for (Timer& t : timers_) {
      if (now >= t.next) {
        t.next = now + t.period;
        t.fn();
        if (stop_requested_.load()) break;
      }
    }
    if (now >= next_heartbeat) {
      publish_status();
      next_heartbeat = now + heartbeat;
    }
    if (watchdog_usec_ > 0 && now >= next_watchdog) {
      sd_notify(0, "WATCHDOG=1");
      next_watchdog = now + watchdog;
    }
  }
  sd_notify(0, "STOPPING=1");
  spdlog::info("{} stopping (received {}, rejected {}, published {})", service_, counters_.received, counters_.rejected,
               counters_.published);
  return exit_code_.load();
}

void quarantine_state_row(ServiceRuntime& rt, state::StateStore& store, std::string_view ns, const std::string& key,
                          const std::string& why) {
  spdlog::error(
      "state store '{}': the {} row of '{}' cannot be read back ({}): moved to the quarantine table, "
      "'{}' starts without its history",
      store.path().string(), ns, key, why, key);
  store.quarantine(ns, key, why);
  rt.count_rejected("corrupt_state: '" + key + "': " + why);
}

int guarded_main(const std::string& service, const std::function<int()>& body) {
  // What goes wrong before setup_logging (a configuration error) is logged on stderr too, not on spdlog's
  // default stdout logger.
  if (spdlog::default_logger()->name() != service) install_stderr_logger(service);
  try {
    return body();
  } catch (const ConfigError& e) {
    spdlog::error("{}: configuration error: {}", service, e.what());
    return kExitConfig;
  } catch (const dds::DdsError& e) {
    spdlog::error("{}: DDS failure: {}", service, e.what());
    return kExitFailure;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", service, e.what());
    return kExitFailure;
  }
}

}  // namespace phm::service
