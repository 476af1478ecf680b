// dds_security_test.cpp: DDS Security on the bus, with the real executables and credentials made
// by deploy/security/phm-security (one CA, one identity and permissions document per participant):
//  - a participant without credentials, or with credentials of another CA, receives nothing (not
//    even the transient-local data a late joiner is replayed) and injects nothing (the secured
//    phm-feature counts no window from it), while the secured participants work (positive control);
//  - a participant with a valid identity whose permissions were signed by another CA is created
//    (its own configuration is consistent) but the secured peers refuse it: no reader ever matches.
// Observations are DDS samples (phm-probe output, ServiceStatus counters), never log lines.
#include "ops_support.hpp"

#include <deque>

namespace phm::testing::ops {
namespace {

using namespace std::chrono_literals;

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() != '{') continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::parse_error&) {
    }
  }
  return out;
}

class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("dds-security");
    phm_security("init", creds(), {"feature", "ema_bench", "watch", "probe", "ema_mixed"});
    phm_security("init", foreign(), {"ema_rogue", "probe_rogue", "ema_mixed"});
    // ema_mixed: its identity is from our CA, its permissions (and the governance and permissions
    // CA it trusts) from the other one. Its own participant is consistent.
    const std::filesystem::path m = mixed();
    std::filesystem::copy(creds() / "ema_mixed", m);
    for (const char* f : {"permissions.p7s", "governance.p7s"}) {
      std::filesystem::copy_file(foreign() / "ema_mixed" / f, m / f, std::filesystem::copy_options::overwrite_existing);
    }
    std::filesystem::copy_file(foreign() / "ca" / "ca.pem", m / "permissions_ca.pem");
    replace_in_file(m / "cyclone.xml", (creds() / "ema_mixed").string() + "/", m.string() + "/");
    if (replace_in_file(m / "cyclone.xml", "<PermissionsCA>file:" + (m / "ca.pem").string(),
                        "<PermissionsCA>file:" + (m / "permissions_ca.pem").string()) != 1) {
      throw std::runtime_error("mixed config: no PermissionsCA");
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path creds() { return dir_->path() / "creds"; }
  static std::filesystem::path foreign() { return dir_->path() / "foreign"; }
  static std::filesystem::path mixed() { return dir_->path() / "mixed"; }
  static std::string unsecured() { return dds_config_uri(); }

  void TearDown() override {
    if (HasFailure()) {
      for (const ChildProcess& c : procs_) std::cerr << "----- " << c.name() << " -----\n" << c.log() << '\n';
    }
    for (ChildProcess& c : procs_) c.stop(SIGKILL, 1000ms);
  }

  // Common options first: phm-probe's subcommand comes after them.
  ChildProcess& start(const std::string& exe, const std::string& dds_config, std::vector<std::string> args) {
    std::vector<std::string> argv{(bin_dir() / exe).string(),
                                  "--domain",
                                  std::to_string(test_domain()),
                                  "--dds-config",
                                  dds_config,
                                  "--log-level",
                                  "warn"};
    argv.insert(argv.end(), args.begin(), args.end());
    procs_.emplace_back(exe, std::move(argv), dir_->path());
    return procs_.back();
  }

  // A secured phm-feature with a fast heartbeat, waited for until it is ACTIVE on the bus.
  void start_secured_feature(const std::string& instance) {
    start("phm-feature", participant_config(creds(), "feature"),
          {"--instance", instance, "--heartbeat", "0.2", "--state-dir", (dir_->path() / instance).string()});
    std::filesystem::create_directories(dir_->path() / instance);
    ChildProcess& up = start("phm-probe", participant_config(creds(), "probe"),
                             {"expect", "--topic", "phm_service_status", "--timeout", "15", "--match",
                              nlohmann::json{{"service", "phm-feature"}, {"instance", instance}, {"state", 2}}.dump()});
    ASSERT_EQ(up.wait(20s), std::optional<int>(0)) << "the secured phm-feature never became active";
  }

  // The secured feature's counters must read exactly received/rejected (newest heartbeat).
  void expect_feature_counters(const std::string& instance, int received, int rejected) {
    ChildProcess& c = start("phm-probe", participant_config(creds(), "probe"),
                            {"expect", "--topic", "phm_service_status", "--latest", "--timeout", "6", "--match",
                             nlohmann::json{{"service", "phm-feature"},
                                            {"instance", instance},
                                            {"received", received},
                                            {"rejected", rejected}}
                                 .dump()});
    EXPECT_EQ(c.wait(10s), std::optional<int>(0))
        << "phm-feature '" << instance << "' did not report received=" << received << " rejected=" << rejected;
  }

  static ScratchDir* dir_;
  std::deque<ChildProcess> procs_;
};
ScratchDir* DdsSecurity::dir_ = nullptr;

TEST_F(DdsSecurity, ParticipantsWithoutOurCredentialsReceiveNothingAndInjectNothing) {
  start_secured_feature("secure");
  const std::string rogue_window = window_json("ema_rogue", 1).dump();

  // Injection attempts. Unsecured, waiting for a reader: none ever matches.
  ChildProcess& unsec_wait = start("phm-probe", unsecured(),
                                   {"publish", "--topic", "phm_phase_currents", "--json", rogue_window,
                                    "--wait-readers", "1", "--timeout", "3"});
  // Unsecured, writing regardless of readers (the sample is sent, and must go nowhere).
  ChildProcess& unsec_blind = start("phm-probe", unsecured(),
                                    {"publish", "--topic", "phm_phase_currents", "--json", rogue_window,
                                     "--wait-readers", "0", "--timeout", "3"});
  // Credentials of another CA, with a simulator's role there.
  ChildProcess& foreign_wait = start("phm-probe", participant_config(foreign(), "ema_rogue"),
                                     {"publish", "--topic", "phm_phase_currents", "--json", rogue_window,
                                      "--wait-readers", "1", "--timeout", "3"});
  EXPECT_EQ(unsec_wait.wait(10s), std::optional<int>(1)) << "an unsecured writer matched the secured phm-feature";
  EXPECT_EQ(unsec_blind.wait(10s), std::optional<int>(0)) << "the unsecured blind write itself failed";
  EXPECT_EQ(foreign_wait.wait(10s), std::optional<int>(1)) << "a writer of another CA matched the secured phm-feature";

  // Positive control: a secured simulator identity's window is processed and read by phm-watch's identity.
  ChildProcess& sec_pub = start("phm-probe", participant_config(creds(), "ema_bench"),
                                {"publish", "--topic", "phm_phase_currents", "--json", window_json("ema_sec", 1).dump(),
                                 "--wait-readers", "1", "--timeout", "10"});
  EXPECT_EQ(sec_pub.wait(15s), std::optional<int>(0)) << "the secured window was not delivered";
  ChildProcess& sec_read = start("phm-probe", participant_config(creds(), "watch"),
                                 {"expect", "--topic", "phm_feature", "--timeout", "10", "--match",
                                  R"({"actuator_id":"ema_sec"})"});
  ASSERT_EQ(sec_read.wait(15s), std::optional<int>(0)) << "no feature for the secured window";
  const auto features = json_lines(sec_read.log());
  ASSERT_EQ(features.size(), 1u);
  EXPECT_EQ(features[0].at("actuator_id"), "ema_sec");
  EXPECT_GT(features[0].at("f1").get<double>(), 0.0);

  // Reading attempts, after the feature exists: the topics are transient-local, so a participant
  // that could match would be replayed the feature sample and the heartbeats at once.
  ChildProcess& unsec_feature = start("phm-probe", unsecured(), {"expect", "--topic", "phm_feature", "--timeout", "4"});
  ChildProcess& unsec_status = start("phm-probe", unsecured(),
                                     {"expect", "--topic", "phm_service_status", "--timeout", "4", "--match",
                                      R"({"service":"phm-feature"})"});
  ChildProcess& foreign_feature = start("phm-probe", participant_config(foreign(), "probe_rogue"),
                                        {"expect", "--topic", "phm_feature", "--timeout", "4"});
  for (ChildProcess* c : {&unsec_feature, &unsec_status, &foreign_feature}) {
    EXPECT_EQ(c->wait(10s), std::optional<int>(1)) << c->name() << " read from the secured bus";
    EXPECT_TRUE(json_lines(c->log()).empty()) << c->log();
  }

  // The secured feature service saw exactly one window: the secured one.
  expect_feature_counters("secure", 1, 0);
}

TEST_F(DdsSecurity, PermissionsSignedByAnotherCaAreRefusedByThePeers) {
  start_secured_feature("mixed");
  // This process is the participant with a valid identity and foreign-signed permissions: Cyclone
  // creates it (locally, identity, governance and permissions are consistent) ...
  std::optional<dds::Participant> p;
  ASSERT_NO_THROW(p.emplace(test_domain(), file_uri(mixed() / "cyclone.xml")));
  dds::Topic<phm_PhaseCurrentWindow> topic(*p);
  dds::Writer<phm_PhaseCurrentWindow> writer(*p, topic);  // its (foreign) permissions allow this
  // ... while a secured simulator identity matches the feature's reader (positive control) ...
  ChildProcess& sec_pub = start("phm-probe", participant_config(creds(), "ema_bench"),
                                {"publish", "--topic", "phm_phase_currents", "--json", window_json("ema_ok", 1).dump(),
                                 "--wait-readers", "1", "--timeout", "10"});
  EXPECT_EQ(sec_pub.wait(15s), std::optional<int>(0));
  // ... its writer never matches: the feature service refuses its permissions in the handshake.
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  uint32_t matched = 0;
  while (std::chrono::steady_clock::now() < deadline && matched == 0) {
    matched = writer.matched_readers();
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(matched, 0u) << "the secured phm-feature accepted permissions signed by another CA";
  json_io::SampleHolder<phm_PhaseCurrentWindow> h;
  json_io::from_json(window_json("ema_mixed", 1), h);
  writer.write(h.sample);
  std::this_thread::sleep_for(500ms);
  expect_feature_counters("mixed", 1, 0);
}

}  // namespace
}  // namespace phm::testing::ops
