// harness.cpp: see harness.hpp.
#include "harness.hpp"

#include <signal.h>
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
