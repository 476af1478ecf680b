// security_permissions_test.cpp: what the credentials made by deploy/security/phm-security allow a
// participant to do on its own, checked where Cyclone enforces it, at entity creation:
//  - every role's permissions grant exactly the mapping of issue 8 (a writer only on its outputs,
//    a reader only on its inputs), over all eight topics of phm.idl;
//  - a dashboard identity cannot create a writer on phm_phase_currents (nor on anything else) and
//    can read only phm_rul, phm_anomaly and phm_service_status;
//  - permissions signed by another CA, permissions or governance edited after signing, and an
//    identity from another CA are refused: dds_create_participant fails.
// Each check creates its participant in this process, with its own Cyclone config, in the test's
// domain (PHM_TEST_DOMAIN); the domain is deleted before the next config is used.
#include "ops_support.hpp"

#include "phm/common/topic_registry.hpp"

#include <map>
#include <set>

namespace phm::testing::ops {
namespace {

struct Role {
  std::string participant;
  std::set<std::string> publish;
  std::set<std::string> subscribe;
};

std::set<std::string> all_topics() {
  std::set<std::string> s;
  for (std::string_view t : dds::kAllTopics) s.insert(std::string(t));
  return s;
}

// Issue 8's least-privilege mapping (written here independently of the script).
const std::vector<Role>& roles() {
  static const std::vector<Role> r = {
      {"ema_l1",
       {"phm_phase_currents", "phm_force", "phm_sim_truth", "phm_service_status"},
       {"phm_test_command", "phm_force"}},
      {"sequencer", {"phm_test_command", "phm_service_status"}, {"phm_sim_truth", "phm_service_status"}},
      {"feature", {"phm_feature", "phm_service_status"}, {"phm_phase_currents"}},
      {"anomaly", {"phm_anomaly", "phm_service_status"}, {"phm_feature"}},
      {"prognostics", {"phm_rul", "phm_service_status"}, {"phm_feature", "phm_anomaly", "phm_test_command"}},
      {"watch", {"phm_service_status"}, {"phm_rul", "phm_anomaly", "phm_service_status", "phm_feature"}},
      {"fleetdash",
       {"phm_service_status"},
       {"phm_rul", "phm_anomaly", "phm_feature", "phm_service_status", "phm_test_command"}},
      {"dashboard", {}, {"phm_rul", "phm_anomaly", "phm_service_status"}},
      {"probe", {"phm_service_status"}, all_topics()},
  };
  return r;
}

struct Access {
  dds_return_t topic = 0;
  dds_return_t writer = 0;
  dds_return_t reader = 0;
};

// Tries a topic, a writer and a reader on `topic` with the raw C API, to see the return codes.
Access try_access(const dds::Participant& p, std::string_view topic) {
  Access a;
  const bool known = dds::with_topic_type(topic, [&]<typename T>() {
    a.topic = dds_create_topic(p.handle(), dds::TopicTraits<T>::descriptor(), dds::TopicTraits<T>::kName,
                               dds::TopicTraits<T>::qos().get(), nullptr);
    if (a.topic < 0) {
      a.writer = a.reader = a.topic;
      return;
    }
    a.writer = dds_create_writer(p.handle(), a.topic, dds::TopicTraits<T>::writer_qos().get(), nullptr);
    a.reader = dds_create_reader(p.handle(), a.topic, dds::TopicTraits<T>::reader_qos().get(), nullptr);
    if (a.writer > 0) dds_delete(a.writer);
    if (a.reader > 0) dds_delete(a.reader);
    dds_delete(a.topic);
  });
  if (!known) throw std::logic_error("unknown topic");
  return a;
}

class SecurityPermissions : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("permissions");
    std::vector<std::string> names;
    for (const Role& r : roles()) names.push_back(r.participant);
    phm_security("init", creds(), names);
    // A second, unrelated CA that issues a 'feature' with the same subject and permissions.
    phm_security("init", other(), {"feature"});
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path creds() { return dir_->path() / "creds"; }
  static std::filesystem::path other() { return dir_->path() / "other"; }

  // A copy of creds/NAME under a new folder, its cyclone.xml pointing at the copy.
  static std::filesystem::path copy_participant(const std::string& name, const std::string& as) {
    const std::filesystem::path to = dir_->path() / as;
    std::filesystem::remove_all(to);
    std::filesystem::copy(creds() / name, to);
    EXPECT_EQ(replace_in_file(to / "cyclone.xml", (creds() / name).string() + "/", to.string() + "/"), 6);
    return to;
  }

  // dds_create_participant's verdict on a config: the error code, or 0 when it was created.
  static dds_return_t participant_verdict(const std::filesystem::path& config) {
    try {
      dds::Participant p(test_domain(), file_uri(config));
      return 0;
    } catch (const dds::DdsError& e) {
      return e.code();
    }
  }

  static ScratchDir* dir_;
};
ScratchDir* SecurityPermissions::dir_ = nullptr;

TEST_F(SecurityPermissions, EveryRoleMayPublishItsOutputsAndSubscribeItsInputsOnly) {
  for (const Role& role : roles()) {
    SCOPED_TRACE(role.participant);
    dds::Participant p(test_domain(), participant_config(creds(), role.participant));
    for (std::string_view topic_view : dds::kAllTopics) {
      const std::string topic(topic_view);
      const Access a = try_access(p, topic);
      const bool may_write = role.publish.count(topic) > 0, may_read = role.subscribe.count(topic) > 0;
      if (may_write) {
        EXPECT_GT(a.writer, 0) << role.participant << " cannot create its writer on " << topic << ": "
                               << dds_strretcode(a.writer);
      } else {
        EXPECT_EQ(a.writer, DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
            << role.participant << " writer on " << topic << ": "
            << (a.writer > 0 ? "created" : dds_strretcode(a.writer));
      }
      if (may_read) {
        EXPECT_GT(a.reader, 0) << role.participant << " cannot create its reader on " << topic << ": "
                               << dds_strretcode(a.reader);
      } else {
        EXPECT_EQ(a.reader, DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
            << role.participant << " reader on " << topic << ": "
            << (a.reader > 0 ? "created" : dds_strretcode(a.reader));
      }
    }
  }
}

TEST_F(SecurityPermissions, DashboardCannotWritePhaseCurrentsButReadsRulAnomalyAndStatus) {
  dds::Participant p(test_domain(), participant_config(creds(), "dashboard"));
  // Through the project's RAII layer, as a dashboard written against common/ would try it. With no
  // grant at all on phm_phase_currents, Cyclone refuses the topic already (check_create_topic),
  // so there is nothing to create a writer on; the raw C call on a topic handle is refused too.
  try {
    dds::Topic<phm_PhaseCurrentWindow> windows(p);
    try {
      dds::Writer<phm_PhaseCurrentWindow> w(p, windows);
      ADD_FAILURE() << "a dashboard identity created a writer on phm_phase_currents";
    } catch (const dds::DdsError& e) {
      EXPECT_EQ(e.code(), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) << e.what();
    }
  } catch (const dds::DdsError& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) << e.what();
  }
  const Access currents = try_access(p, "phm_phase_currents");
  EXPECT_EQ(currents.writer, DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
  // Where it may read, the topic exists and still no writer can be made on it.
  dds::Topic<phm_RulEstimate> rul(p);
  EXPECT_NO_THROW(dds::Reader<phm_RulEstimate> r(p, rul));
  try {
    dds::Writer<phm_RulEstimate> w(p, rul);
    ADD_FAILURE() << "a dashboard identity created a writer on phm_rul";
  } catch (const dds::DdsError& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) << e.what();
  }
  dds::Topic<phm_AnomalyStatus> anomaly(p);
  EXPECT_NO_THROW(dds::Reader<phm_AnomalyStatus> r(p, anomaly));
  dds::Topic<phm_ServiceStatus> status(p);
  EXPECT_NO_THROW(dds::Reader<phm_ServiceStatus> r(p, status));
  // Not even a heartbeat: a dashboard identity publishes nothing (so it cannot run a phm service).
  EXPECT_THROW(dds::Writer<phm_ServiceStatus> w(p, status), dds::DdsError);
  // And it reads nothing else (features, windows, commands, ground truth).
  for (const char* t : {"phm_feature", "phm_phase_currents", "phm_test_command", "phm_sim_truth", "phm_force"}) {
    EXPECT_EQ(try_access(p, t).reader, DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) << t;
  }
}

TEST_F(SecurityPermissions, PermissionsSignedByAnotherCaAreRefused) {
  const auto control = copy_participant("feature", "feature-control");
  ASSERT_EQ(participant_verdict(control / "cyclone.xml"), 0) << "the unmodified copy must work";
  const auto forged = copy_participant("feature", "feature-other-ca");
  std::filesystem::copy_file(other() / "feature" / "permissions.p7s", forged / "permissions.p7s",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_LT(participant_verdict(forged / "cyclone.xml"), 0) << "permissions signed by another CA were accepted";
}

TEST_F(SecurityPermissions, PermissionsEditedAfterSigningAreRefused) {
  const auto edited = copy_participant("feature", "feature-edited");
  // Grant itself the phase currents: the signed text no longer matches its signature.
  ASSERT_EQ(replace_in_file(edited / "permissions.p7s", "<topic>phm_feature</topic>",
                            "<topic>phm_feature</topic><topic>phm_phase_currents</topic>"),
            1);
  EXPECT_LT(participant_verdict(edited / "cyclone.xml"), 0) << "edited permissions were accepted";
}

TEST_F(SecurityPermissions, GovernanceEditedAfterSigningIsRefused) {
  const auto edited = copy_participant("feature", "feature-governance");
  ASSERT_EQ(replace_in_file(edited / "governance.p7s", "<allow_unauthenticated_participants>false",
                            "<allow_unauthenticated_participants>true"),
            1);
  EXPECT_LT(participant_verdict(edited / "cyclone.xml"), 0) << "an edited governance was accepted";
}

TEST_F(SecurityPermissions, IdentityFromAnotherCaIsRefused) {
  const auto foreign = copy_participant("feature", "feature-foreign-identity");
  for (const char* f : {"identity.pem", "identity_key.pem"}) {
    std::filesystem::copy_file(other() / "feature" / f, foreign / f, std::filesystem::copy_options::overwrite_existing);
  }
  EXPECT_LT(participant_verdict(foreign / "cyclone.xml"), 0) << "an identity from another CA was accepted";
}

}  // namespace
}  // namespace phm::testing::ops
