// harness.cpp: see harness.hpp.
#include "harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace phm::testing {

std::filesystem::path bin_dir() { return PHM_BIN_DIR; }
std::string dds_config_uri() { return std::string("file://") + PHM_DDS_CONFIG; }
uint32_t test_domain() {
  const char* d = std::getenv("PHM_TEST_DOMAIN");
  return d ? static_cast<uint32_t>(std::stoul(d)) : 200;
}

ChildProcess::ChildProcess(std::string name, std::vector<std::string> argv, const std::filesystem::path& log_dir)
    : name_(std::move(name)) {
  static int counter = 0;
  log_path_ = log_dir / (name_ + "." + std::to_string(++counter) + ".log");
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    // Child: die with the test process, whatever happens to it.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    // Signals blocked by the test process's threads must not stay blocked in the service.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    const int fd = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(args[0], args.data());
    _exit(127);
  }
}

ChildProcess::ChildProcess(ChildProcess&& o) noexcept
    : name_(std::move(o.name_)), log_path_(std::move(o.log_path_)), pid_(std::exchange(o.pid_, -1)), exit_code_(o.exit_code_) {}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exit_code_) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

namespace {
int decode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}
}  // namespace

bool ChildProcess::running() {
  if (exit_code_) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    exit_code_ = decode(status);
    return false;
  }
  return true;
}

std::optional<int> ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exit_code_;
}

std::optional<int> ChildProcess::stop(int sig, std::chrono::milliseconds timeout) {
  if (!running()) return exit_code_;
  kill(pid_, sig);
  if (auto rc = wait(timeout)) return rc;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  exit_code_ = decode(status);
  return std::nullopt;
}

std::string ChildProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {
std::filesystem::path make_scratch_dir() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("phm-it-" + std::to_string(getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}
}  // namespace

TestBus::TestBus()
    : domain_(test_domain()), dir_(make_scratch_dir()), participant_(domain_, dds_config_uri()) {}

TestBus::~TestBus() {
  dump_logs_on_failure(*this);
  for (ChildProcess& c : children_) c.stop(SIGKILL, std::chrono::milliseconds(1000));
  children_.clear();
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir_);
}

ChildProcess& TestBus::start(const std::string& executable, std::vector<std::string> args) {
  std::vector<std::string> argv{(bin_dir() / executable).string(), "--domain", std::to_string(domain_),
                                "--dds-config", dds_config_uri()};
  argv.insert(argv.end(), args.begin(), args.end());
  children_.emplace_back(executable, std::move(argv), dir_);
  return children_.back();
}

void dump_logs_on_failure(TestBus& bus) {
  if (!::testing::Test::HasFailure()) return;
  for (const ChildProcess& c : bus.children()) {
    std::cerr << "----- log of " << c.name() << " (pid " << c.pid() << ") -----\n" << c.log() << '\n';
  }
}

}  // namespace phm::testing
