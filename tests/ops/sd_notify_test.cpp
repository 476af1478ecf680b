// sd_notify_test.cpp: a real service (phm-feature) speaks the systemd notify protocol the units
// rely on (Type=notify, WatchdogSec=, NotifyAccess=main). The test plays the service manager: it
// binds a unix datagram socket, starts the service with NOTIFY_SOCKET, WATCHDOG_USEC and
// WATCHDOG_PID set as systemd sets them, and checks what arrives, with the sender's credentials:
// READY=1 once, after the service is on the bus (its ACTIVE heartbeat is seen by then); WATCHDOG=1
// repeatedly, never more than WATCHDOG_USEC apart; STOPPING=1 after SIGTERM, then exit 0; and no
// watchdog pings when WATCHDOG_PID names another process (sd_watchdog_enabled semantics).
#include "harness.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

namespace phm::testing {
namespace {

using Clock = std::chrono::steady_clock;

struct Datagram {
  std::string text;
  pid_t sender = -1;
  Clock::time_point at;
};

// The service manager's end: a bound SOCK_DGRAM unix socket with SO_PASSCRED.
class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket");
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.string().size() >= sizeof addr.sun_path) throw std::runtime_error("socket path too long");
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    std::filesystem::remove(path);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) throw std::runtime_error("bind");
    const int one = 1;
    if (setsockopt(fd_, SOL_SOCKET, SO_PASSCRED, &one, sizeof one) != 0) throw std::runtime_error("SO_PASSCRED");
  }
  ~NotifySocket() {
    close(fd_);
    std::filesystem::remove(path_);
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  // The next datagram within `timeout`, or nothing.
  std::optional<Datagram> receive(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    char buf[4096];
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(ucred))];
    iovec iov{buf, sizeof buf};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = recvmsg(fd_, &msg, 0);
    if (n < 0) return std::nullopt;
    Datagram d;
    d.text.assign(buf, static_cast<std::size_t>(n));
    d.at = Clock::now();
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS) {
        ucred cred{};
        std::memcpy(&cred, CMSG_DATA(c), sizeof cred);
        d.sender = cred.pid;
      }
    }
    return d;
  }

  // Every datagram until `until` is true of one or the timeout passes.
  std::vector<Datagram> receive_until(std::chrono::milliseconds timeout,
                                      const std::function<bool(const Datagram&)>& until) {
    std::vector<Datagram> got;
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      auto d = receive(std::max(left, std::chrono::milliseconds(1)));
      if (!d) continue;
      got.push_back(*d);
      if (until(*d)) break;
    }
    return got;
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// A variable of a notify message ("READY=1\nSTATUS=..." holds READY=1).
bool has_line(const std::string& message, const std::string& line) {
  std::size_t start = 0;
  while (start <= message.size()) {
    const std::size_t end = std::min(message.find('\n', start), message.size());
    if (message.compare(start, end - start, line) == 0) return true;
    start = end + 1;
  }
  return false;
}

// fork + exec with the systemd variables in the child's environment; WATCHDOG_PID is the child's
// own pid (as systemd sets it) unless `watchdog_pid_override` is given.
struct Service {
  pid_t pid = -1;
  std::filesystem::path log;
  ~Service() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::nullopt;
  }
};

void start_service(Service& s, std::vector<std::string> argv, const std::filesystem::path& socket_path,
                   uint64_t watchdog_usec, std::optional<pid_t> watchdog_pid_override) {
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = getpid();
  s.pid = fork();
  ASSERT_GE(s.pid, 0);
  if (s.pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
    setenv("WATCHDOG_USEC", std::to_string(watchdog_usec).c_str(), 1);
    setenv("WATCHDOG_PID", std::to_string(watchdog_pid_override.value_or(getpid())).c_str(), 1);
    const int fd = open(s.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(args[0], args.data());
    _exit(127);
  }
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class SdNotify : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("phm-ops-notify-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (HasFailure()) {
      std::cerr << "----- service log -----\n" << read_file(dir_ / "service.log") << '\n';
    } else {
      std::filesystem::remove_all(dir_);
    }
  }
  std::vector<std::string> feature_argv(const std::string& instance) const {
    return {(bin_dir() / "phm-feature").string(),
            "--domain",
            std::to_string(test_domain()),
            "--dds-config",
            dds_config_uri(),
            "--instance",
            instance,
            "--state-dir",
            dir_.string(),
            "--heartbeat",
            "0.2"};
  }
  std::filesystem::path dir_;
};

TEST_F(SdNotify, ReadyWatchdogAndStoppingFromTheMainProcess) {
  const uint64_t watchdog_usec = 1'000'000;  // systemd pings are due every WATCHDOG_USEC at the latest
  NotifySocket sock(dir_ / "notify.sock");
  // The test's own participant sees the service's heartbeat: READY=1 must not come before it is
  // on the bus.
  dds::Participant participant(test_domain(), dds_config_uri());
  dds::Subscription<phm_ServiceStatus> status(participant);

  Service svc;
  svc.log = dir_ / "service.log";
  start_service(svc, feature_argv("notify"), dir_ / "notify.sock", watchdog_usec, std::nullopt);
  ASSERT_GT(svc.pid, 0);

  const auto t0 = Clock::now();
  auto got = sock.receive_until(std::chrono::seconds(15),
                                [](const Datagram& d) { return has_line(d.text, "READY=1"); });
  ASSERT_FALSE(got.empty()) << "no notify message within 15 s";
  ASSERT_TRUE(has_line(got.back().text, "READY=1")) << "last message: " << got.back().text;
  EXPECT_EQ(got.back().sender, svc.pid) << "READY=1 not sent by the main process (NotifyAccess=main)";
  for (std::size_t i = 0; i + 1 < got.size(); ++i) {
    EXPECT_FALSE(has_line(got[i].text, "WATCHDOG=1")) << "WATCHDOG=1 before READY=1";
  }
  std::cout << "READY=1 after " << std::chrono::duration<double>(got.back().at - t0).count() << " s\n";

  // By READY=1 the service has published its ACTIVE heartbeat (it is on the bus).
  const auto active = collect<phm_ServiceStatus>(
      status, std::chrono::seconds(5),
      [](const auto& v) {
        for (const auto& j : v) {
          if (j.at("instance") == "notify" && j.at("state") == static_cast<int>(phm_ACTIVE)) return true;
        }
        return false;
      },
      participant);
  EXPECT_FALSE(active.empty()) << "READY=1 was sent but no ACTIVE ServiceStatus appeared on the bus";

  // Watchdog: at least 4 pings in the next 2.5 s, from the main process, none more than
  // WATCHDOG_USEC apart (the service pings every WATCHDOG_USEC/2), and READY=1 only once.
  std::vector<Clock::time_point> pings;
  const auto watch_end = Clock::now() + std::chrono::milliseconds(2500);
  Clock::time_point last = got.back().at;
  double max_gap_s = 0.0;
  while (Clock::now() < watch_end) {
    auto d = sock.receive(std::chrono::milliseconds(100));
    if (!d) continue;
    EXPECT_FALSE(has_line(d->text, "READY=1")) << "READY=1 sent twice";
    if (has_line(d->text, "WATCHDOG=1")) {
      EXPECT_EQ(d->sender, svc.pid) << "WATCHDOG=1 not from the main process";
      max_gap_s = std::max(max_gap_s, std::chrono::duration<double>(d->at - last).count());
      last = d->at;
      pings.push_back(d->at);
    }
  }
  max_gap_s = std::max(max_gap_s, std::chrono::duration<double>(watch_end - last).count());
  std::cout << pings.size() << " WATCHDOG=1 in 2.5 s, largest gap " << max_gap_s << " s\n";
  EXPECT_GE(pings.size(), 4u);
  EXPECT_LT(max_gap_s, 1e-6 * static_cast<double>(watchdog_usec)) << "systemd would have killed the service";

  // SIGTERM: STOPPING=1 from the main process, then exit 0.
  ASSERT_EQ(kill(svc.pid, SIGTERM), 0);
  got = sock.receive_until(std::chrono::seconds(3), [](const Datagram& d) { return has_line(d.text, "STOPPING=1"); });
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(has_line(got.back().text, "STOPPING=1")) << "no STOPPING=1 within 3 s of SIGTERM";
  EXPECT_EQ(got.back().sender, svc.pid);
  EXPECT_EQ(svc.wait_exit(std::chrono::seconds(3)), std::optional<int>(0));
}

TEST_F(SdNotify, NoWatchdogPingsWhenWatchdogPidIsAnotherProcess) {
  // systemd sets WATCHDOG_PID to the main pid; a child that inherits the variables must not ping.
  NotifySocket sock(dir_ / "notify.sock");
  Service svc;
  svc.log = dir_ / "service.log";
  start_service(svc, feature_argv("notify-other"), dir_ / "notify.sock", 200'000, getpid());
  ASSERT_GT(svc.pid, 0);
  auto got = sock.receive_until(std::chrono::seconds(15),
                                [](const Datagram& d) { return has_line(d.text, "READY=1"); });
  ASSERT_FALSE(got.empty());
  ASSERT_TRUE(has_line(got.back().text, "READY=1"));
  // 1 s = 5 watchdog periods: a service that ignored WATCHDOG_PID would ping about 10 times.
  const auto more = sock.receive_until(std::chrono::seconds(1), [](const Datagram&) { return false; });
  for (const Datagram& d : more) EXPECT_FALSE(has_line(d.text, "WATCHDOG=1")) << d.text;
  ASSERT_EQ(kill(svc.pid, SIGTERM), 0);
  EXPECT_EQ(svc.wait_exit(std::chrono::seconds(3)), std::optional<int>(0));
}

}  // namespace
}  // namespace phm::testing
