// The processing-node skeleton (common/include/phm/common/processing_node.hpp): restore with quarantine, the
// replay and repeat rule, the input checks and the batch's record, on a real store and a real participant.
#include "phm/common/processing_node.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <map>

namespace phm::service {
namespace {

using ::testing::HasSubstr;

constexpr uint32_t kDomain = 229;  // common_test's own domain: only in-process traffic

std::filesystem::path fresh_dir(const char* name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("phm-processing-node-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

struct Fixture {
  ShutdownSignals signals;
  CommonOptions common;
  std::optional<ServiceRuntime> rt;
  ProcessingOptions options;
  Fixture() {
    common.domain = kDomain;
    common.dds_config = std::string("file://") + PHM_DDS_CONFIG;
    rt.emplace("phm-test", common, signals);
  }
};

dds_sample_info_t written_at(dds_time_t t) {
  dds_sample_info_t i{};
  i.source_timestamp = t;
  return i;
}

TEST(ProcessingNode, WithoutAStateDirectoryNothingIsRecordedAndNothingIsSkipped) {
  Fixture f;
  ProcessingNode node(*f.rt, f.options, "x.db", "x", "x/marks");
  EXPECT_FALSE(node.persistent());
  node.mark_dirty("ema_1");
  node.mark_processed("ema_1", 7);
  bool serialised = false;
  node.flush([&](const std::string&) -> state::StateWriter::Value {
    serialised = true;
    return [] { return std::string("{}"); };
  });
  EXPECT_FALSE(serialised);
  EXPECT_FALSE(node.skip_processed("ema_1", 7, written_at(dds_time())));
  EXPECT_EQ(node.restore([](const std::string&, const std::string&) { return std::string(); }), 0u);
}

// A bad row is quarantined, counted with the actuator named, and the others are taken.
TEST(ProcessingNode, RestoreQuarantinesAnUnreadableRowAndGoesOn) {
  const auto dir = fresh_dir("restore");
  {
    state::StateStore s(dir / "x.db");
    s.put("x", "ema_good", "ok 1");
    s.put("x", "ema_bad", "garbage");
  }
  Fixture f;
  f.options.state_dir = dir.string();
  std::map<std::string, std::string> taken;
  {
    ProcessingNode node(*f.rt, f.options, "x.db", "x", "x/marks");
    const std::size_t n = node.restore([&](const std::string& key, const std::string& text) -> std::string {
      if (text.rfind("ok", 0) != 0) return "not ok";
      taken[key] = text;
      return "";
    });
    EXPECT_EQ(n, 1u);
    EXPECT_EQ(f.rt->counters().rejected, 1u);
    EXPECT_THAT(f.rt->counters().last_rejection, HasSubstr("corrupt_state: 'ema_bad': not ok"));
  }
  EXPECT_EQ(taken, (std::map<std::string, std::string>{{"ema_good", "ok 1"}}));
  state::StateStore s(dir / "x.db");
  EXPECT_EQ(s.list("x").size(), 1u);
  ASSERT_EQ(s.quarantined("x").size(), 1u);
  EXPECT_EQ(s.quarantined("x").front().first, "ema_bad");
  std::filesystem::remove_all(dir);
}

// Processed before this process started: the replay, skipped silently; after: a repeat, rejected. The
// marks of the batch, those handed to the writer and those in the store all count.
TEST(ProcessingNode, AProcessedTestIdIsAReplayOrARepeat) {
  const auto dir = fresh_dir("replay");
  {
    state::StateStore s(dir / "x.db");
    s.mark_processed("x/marks", "ema_1", 3);
  }
  Fixture f;
  f.options.state_dir = dir.string();
  ProcessingNode node(*f.rt, f.options, "x.db", "x", "x/marks");
  const auto before_start = written_at(0);
  const auto now = written_at(dds_time() + DDS_SECS(1));
  EXPECT_TRUE(node.skip_processed("ema_1", 3, before_start));  // in the store, replayed
  EXPECT_EQ(f.rt->counters().rejected, 0u);
  EXPECT_TRUE(node.skip_processed("ema_1", 3, now));  // in the store, written again now
  EXPECT_EQ(f.rt->counters().rejected, 1u);
  EXPECT_THAT(f.rt->counters().last_rejection, HasSubstr("repeated_test_id"));
  EXPECT_FALSE(node.skip_processed("ema_1", 4, now));
  node.mark_processed("ema_1", 4);  // this batch's
  EXPECT_TRUE(node.skip_processed("ema_1", 4, now));
  node.mark_dirty("ema_1");
  node.flush([](const std::string& a) -> state::StateWriter::Value { return [a] { return "state of " + a; }; });
  EXPECT_TRUE(node.skip_processed("ema_1", 4, before_start));  // handed to the writer (or committed)
  EXPECT_FALSE(node.skip_processed("ema_2", 4, now));
  std::filesystem::remove_all(dir);
}

TEST(ProcessingNode, TheBatchsRecordIsOneTransactionOfRowsAndMarks) {
  const auto dir = fresh_dir("flush");
  Fixture f;
  f.options.state_dir = dir.string();
  {
    ProcessingNode node(*f.rt, f.options, "x.db", "x", "x/marks");
    node.mark_dirty("ema_1");
    node.mark_dirty("ema_2");
    node.mark_processed("ema_1", 11);
    std::vector<std::string> snapshots;
    node.flush([&](const std::string& a) -> state::StateWriter::Value {
      snapshots.push_back(a);  // on the loop, once per dirty actuator
      return [a] { return "state of " + a; };
    });
    EXPECT_EQ(snapshots, (std::vector<std::string>{"ema_1", "ema_2"}));
    node.flush([&](const std::string& a) -> state::StateWriter::Value {
      ADD_FAILURE() << "nothing is dirty after a flush, not even " << a;
      return [] { return std::string(); };
    });
  }  // the writer commits what is pending before it ends
  state::StateStore s(dir / "x.db");
  EXPECT_EQ(s.list("x"), (std::vector<std::pair<std::string, std::string>>{{"ema_1", "state of ema_1"},
                                                                           {"ema_2", "state of ema_2"}}));
  EXPECT_TRUE(s.processed("x/marks", "ema_1", 11));
  EXPECT_FALSE(s.processed("x/marks", "ema_2", 11));
  std::filesystem::remove_all(dir);
}

TEST(ProcessingNode, TheInputChecksRejectWithTheirKeys) {
  Fixture f;
  f.options.allowed_actuators = {"ema_1", "ema_2"};
  f.options.max_actuators = 2;
  ProcessingNode node(*f.rt, f.options, "x.db", "x", "x/marks");
  EXPECT_TRUE(node.accept_actuator("ema_1"));
  EXPECT_FALSE(node.accept_actuator("ema_9"));
  EXPECT_THAT(f.rt->counters().last_rejection, HasSubstr("unknown_actuator"));
  EXPECT_FALSE(node.accept_actuator("bad id"));
  EXPECT_THAT(f.rt->counters().last_rejection, HasSubstr("actuator_id_not_printable"));
  EXPECT_TRUE(node.room_for("ema_2", 1));
  EXPECT_FALSE(node.room_for("ema_3", 2));
  EXPECT_THAT(f.rt->counters().last_rejection, HasSubstr("too_many_actuators"));
  EXPECT_EQ(f.rt->counters().rejected, 3u);
}

TEST(ProcessingOptions, DeclaresTheSharedKeys) {
  ProcessingOptions o;
  Parameters p("phm-test");
  o.declare_store(p);
  o.declare_inputs(p);
  p.apply(nlohmann::json::parse(R"({"state_dir": "var/state", "max_uncommitted": 5, "allowed_actuators": ["a"],
                                    "max_queued_samples": 0, "max_actuators": 10})"));
  EXPECT_EQ(o.state_dir, "var/state");
  EXPECT_EQ(o.max_uncommitted, 5u);
  EXPECT_EQ(o.allowed_actuators, std::vector<std::string>{"a"});
  EXPECT_EQ(o.max_queued_samples, 0);
  EXPECT_EQ(o.max_actuators, 10u);
  EXPECT_THROW(p.apply(nlohmann::json::parse(R"({"max_uncommitted": 0})")), ConfigError);
}

}  // namespace
}  // namespace phm::service
