// ops_support.hpp: helpers of the operations tests (tests/ops): DDS Security credentials made with
// the real deploy/security/phm-security, Cyclone configs derived from them, and valid
// phase-current windows as JSON for phm-probe.
#pragma once

#include "harness.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace phm::testing::ops {

// deploy/security/phm-security of this source tree (set by CMake).
inline std::filesystem::path security_tool() { return PHM_SECURITY_TOOL; }

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  if (!(out << text)) throw std::runtime_error("cannot write " + p.string());
}

// Replaces every occurrence of `from` in the file; returns how many there were.
inline int replace_in_file(const std::filesystem::path& p, const std::string& from, const std::string& to) {
  std::string text = read_text(p);
  int n = 0;
  for (std::size_t pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
    ++n;
  }
  write_text(p, text);
  return n;
}

// Runs `phm-security <command> --out DIR --participants NAMES...`; throws when it fails.
inline void phm_security(const std::string& command, const std::filesystem::path& out,
                         const std::vector<std::string>& participants) {
  std::string cmd = security_tool().string() + " " + command + " --out '" + out.string() + "' --participants";
  for (const std::string& p : participants) cmd += " " + p;
  cmd += " >'" + out.string() + ".log' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::string log;
    try {
      log = read_text(out.string() + ".log");
    } catch (...) {
    }
    throw std::runtime_error("'" + cmd + "' failed:\n" + log);
  }
}

inline std::string file_uri(const std::filesystem::path& p) { return "file://" + p.string(); }

// The Cyclone config phm-security wrote for `name` under `dir`.
inline std::string participant_config(const std::filesystem::path& dir, const std::string& name) {
  return file_uri(dir / name / "cyclone.xml");
}

// A balanced three-phase window the feature service accepts: `cycles` periods of a 50 Hz sine at
// 10 kHz, monitored role.
inline nlohmann::json window_json(const std::string& actuator, uint64_t test_id, double amplitude_a = 5.0) {
  const double rate_hz = 10000.0, f_hz = 50.0;
  const int n = 400;  // 2 cycles
  std::vector<double> a, b, c;
  for (int k = 0; k < n; ++k) {
    const double t = k / rate_hz, w = 2.0 * M_PI * f_hz * t;
    a.push_back(amplitude_a * std::sin(w));
    b.push_back(amplitude_a * std::sin(w - 2.0 * M_PI / 3.0));
    c.push_back(amplitude_a * std::sin(w + 2.0 * M_PI / 3.0));
  }
  return {{"actuator_id", actuator},
          {"test_id", test_id},
          {"flight_hours", 1.0 + static_cast<double>(test_id)},
          {"sample_rate_hz", rate_hz},
          {"i_a", a},
          {"i_b", b},
          {"i_c", c},
          {"surface_id", "aileron_l"},
          {"role", 0}};
}

// A scratch folder per test, kept when the test failed.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : tag;
    path_ = std::filesystem::temp_directory_path() / ("phm-ops-" + std::to_string(getpid()) + "-" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(path_);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace phm::testing::ops
