// child_process.hpp: one executable in its own process, for the integration tests and phm-eval --bus.
//
// The child gets PR_SET_PDEATHSIG(SIGKILL), so it dies with its parent even when the parent crashes or
// is killed; the destructor kills and reaps it if it is still running. Its stdout and stderr go to a
// log file.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace phm::process {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with stdout and stderr to log_dir/<name>.<n>.log (n counts the children
  // of this process). Throws std::runtime_error if fork fails.
  ChildProcess(std::string name, std::vector<std::string> argv, const std::filesystem::path& log_dir);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& other) noexcept;

  pid_t pid() const { return pid_; }
  bool running();
  // Sends `sig`, waits up to `timeout` for the exit; returns the exit code (128+signal when
  // killed by a signal), or nullopt if it did not exit in time (then it is SIGKILLed).
  std::optional<int> stop(int sig = SIGTERM, std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));
  // Waits for the process to exit on its own.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  std::string log() const;
  const std::filesystem::path& log_path() const { return log_path_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::filesystem::path log_path_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

}  // namespace phm::process
