// harness.cpp: see harness.hpp.
#include "harness.hpp"

#include "phm/common/idl_util.hpp"

#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <thread>

namespace phm::testing {

std::filesystem::path bin_dir() { return PHM_BIN_DIR; }
std::string dds_config_uri() { return std::string("file://") + PHM_DDS_CONFIG; }
uint32_t test_domain() {
  const char* d = std::getenv("PHM_TEST_DOMAIN");
  return d ? static_cast<uint32_t>(std::stoul(d)) : 200;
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

TestBus::TestBus(std::string dds_config)
    : domain_(test_domain()),
      dds_config_(std::move(dds_config)),
      dir_(make_scratch_dir()),
      participant_(domain_, dds_config_) {}

TestBus::~TestBus() {
  dump_logs_on_failure(*this);
  for (ChildProcess& c : children_) c.stop(SIGKILL, std::chrono::milliseconds(1000));
  children_.clear();
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir_);
}

ChildProcess& TestBus::start(const std::string& executable, std::vector<std::string> args) {
  std::vector<std::string> argv{(bin_dir() / executable).string(), "--domain", std::to_string(domain_), "--dds-config",
                                dds_config_};
  argv.insert(argv.end(), args.begin(), args.end());
  children_.emplace_back(executable, std::move(argv), dir_);
  return children_.back();
}

std::set<std::string> active_services(dds::Subscription<phm_ServiceStatus>& sub, const std::string& instance,
                                      std::size_t count, std::chrono::milliseconds timeout,
                                      const dds::Participant& participant) {
  std::set<std::string> active;
  collect<phm_ServiceStatus>(
      sub, timeout,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j.at("instance") == instance && j.at("state") == static_cast<int>(phm_ACTIVE))
            active.insert(j.at("service"));
        }
        return active.size() >= count;
      },
      participant);
  return active;
}

phm_PhaseCurrentWindow TestWindow::to_sample() const {
  phm_PhaseCurrentWindow s{};
  idl::set_string(s.actuator_id, actuator);
  idl::set_string(s.surface_id, "aileron_it");
  s.test_id = test_id;
  s.flight_hours = flight_hours;
  s.sample_rate_hz = sample_rate_hz;
  s.role = role;
  idl::borrow_sequence(s.i_a, i[0]);
  idl::borrow_sequence(s.i_b, i[1]);
  idl::borrow_sequence(s.i_c, i[2]);
  idl::borrow_sequence(s.v_a, v[0]);
  idl::borrow_sequence(s.v_b, v[1]);
  idl::borrow_sequence(s.v_c, v[2]);
  idl::borrow_sequence(s.ihat_a, ihat[0]);
  idl::borrow_sequence(s.ihat_b, ihat[1]);
  idl::borrow_sequence(s.ihat_c, ihat[2]);
  return s;
}

TestWindow valid_window(uint64_t test_id, std::size_t n, double imbalance) {
  TestWindow w;
  w.test_id = test_id;
  w.flight_hours = 1.5 * static_cast<double>(test_id);
  for (std::size_t p = 0; p < 3; ++p) {
    const double phase = -2.0 * std::numbers::pi * static_cast<double>(p) / 3.0;
    const double amp = p == 0 ? 8.0 * imbalance : 8.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / w.sample_rate_hz;
      const double arg = 2.0 * std::numbers::pi * 200.0 * t + phase;
      w.i[p].push_back(static_cast<float>(amp * std::cos(arg)));
      w.v[p].push_back(static_cast<float>(40.0 * std::cos(arg + 0.3)));
      w.ihat[p].push_back(static_cast<float>(8.0 * std::cos(arg)));
    }
  }
  return w;
}

void dump_logs_on_failure(TestBus& bus) {
  if (!::testing::Test::HasFailure()) return;
  for (const ChildProcess& c : bus.children()) {
    std::cerr << "----- log of " << c.name() << " (pid " << c.pid() << ") -----\n" << c.log() << '\n';
  }
}

}  // namespace phm::testing
