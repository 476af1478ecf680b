// dds_layer_test.cpp: the RAII layer over the Cyclone C API, in one process (no child processes):
// round trip of every topic type, the named QoS profiles as Cyclone reads them back, error paths.
#include "phm/common/dds.hpp"
#include "phm/common/dds_serialized.hpp"
#include "phm/common/idl_util.hpp"
#include "phm/common/json_io.hpp"
#include "phm/common/service.hpp"
#include "phm/common/state_store.hpp"
#include "phm/common/topic_registry.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace phm {
namespace {

std::string loopback() { return std::string("file://") + PHM_DDS_CONFIG; }
constexpr dds_domainid_t kDomain = 229;  // this executable's own domain; only in-process traffic

template <typename T>
void round_trip(const dds::Participant& p) {
  dds::Subscription<T> sub(p);
  dds::Publisher<T> pub(p);
  json_io::SampleHolder<T> h;
  nlohmann::json j = json_io::to_json(T{});
  // Give every string field a value and every sequence some samples, so nothing round-trips by luck.
  for (auto& [k, v] : j.items()) {
    if (v.is_string())
      v = "id_" + k;
    else if (v.is_array() && k != "segments")
      v = {1.5, -2.25, 3.0};
    else if (v.is_number_float() || v.is_null())
      v = 0.5;
    else if (v.is_number_unsigned())
      v = 7;
  }
  json_io::from_json(j, h);
  pub.write(h.sample);
  dds::WaitSet ws(p);
  ws.attach(sub.condition(), 1);
  std::vector<nlohmann::json> got;
  for (int i = 0; i < 50 && got.empty(); ++i) {
    ws.wait(std::chrono::milliseconds(100));
    sub.reader().take_each([&](const T& s, const dds_sample_info_t&) { got.push_back(json_io::to_json(s)); });
  }
  ASSERT_EQ(got.size(), 1u) << dds::TopicTraits<T>::kName;
  EXPECT_EQ(got[0], j) << dds::TopicTraits<T>::kName;
}

TEST(DdsLayer, EveryTopicTypeRoundTripsInProcess) {
  dds::Participant p(kDomain, loopback());
  for (std::string_view topic : dds::kAllTopics) {
    ASSERT_TRUE(dds::with_topic_type(topic, [&]<typename T>() { round_trip<T>(p); })) << topic;
  }
  EXPECT_FALSE(dds::with_topic_type("phm_no_such_topic", []<typename T>() {}));
}

// A window taken in serialised form (SerializedSamples) and deserialised into the caller's kept
// samples, as phm-feature does with one it cannot read in place: a window of the same length reuses
// the sequence buffers of the previous one (no allocation per window, the point of SampleBuffers), a
// longer one gets larger buffers, and release_if frees what the caller drops.
TEST(DdsLayer, DeserialisingReusesTheBuffersOfTheCallersSamples) {
  // A domain of its own: ctest runs each test of this executable as a process, and the round trip
  // above writes windows on kDomain too (transient-local, so even a late reader would get them).
  dds::Participant p(kDomain - 4, loopback());
  dds::Subscription<phm_PhaseCurrentWindow> sub(p);
  dds::Publisher<phm_PhaseCurrentWindow> pub(p);
  dds::SerializedSamples taken(4);
  dds::SampleBuffers<phm_PhaseCurrentWindow> inbox(4);
  auto write = [&](uint64_t test_id, std::size_t n) {
    std::vector<float> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = static_cast<float>(test_id * 100000 + k);
    phm_PhaseCurrentWindow w{};
    idl::set_string(w.actuator_id, "ema_left");
    w.test_id = test_id;
    idl::borrow_sequence(w.i_a, x);
    pub.write(w);
  };
  auto take_one = [&]() -> const phm_PhaseCurrentWindow& {
    for (int i = 0; i < 50; ++i) {
      if (taken.take(sub.reader()) == 1) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_TRUE(taken.size() == 1 && taken.valid(0));
    EXPECT_TRUE(taken.size() == 1 && taken.deserialize(0, inbox, 0));
    return inbox.sample(0);
  };
  write(1, 5000);
  const float* first = take_one().i_a._buffer;
  ASSERT_NE(first, nullptr);
  write(2, 5000);
  const phm_PhaseCurrentWindow& second = take_one();
  EXPECT_EQ(second.test_id, 2u);
  ASSERT_EQ(second.i_a._length, 5000u);
  EXPECT_EQ(second.i_a._buffer, first) << "the buffer of the same length was not reused";
  EXPECT_EQ(second.i_a._buffer[4999], 204999.0f);
  write(3, 9000);
  const phm_PhaseCurrentWindow& third = take_one();
  ASSERT_EQ(third.i_a._length, 9000u);
  EXPECT_GE(third.i_a._maximum, 9000u);
  EXPECT_EQ(third.i_a._buffer[8999], 308999.0f);
  inbox.release_if([](const phm_PhaseCurrentWindow& w) { return w.i_a._maximum > 8192; });
  EXPECT_EQ(inbox.sample(0).i_a._buffer, nullptr);
  EXPECT_EQ(inbox.sample(0).i_a._maximum, 0u);
  write(4, 10);
  EXPECT_EQ(take_one().i_a._buffer[9], 400009.0f);
}

TEST(DdsLayer, QosProfilesAreWhatCycloneSees) {
  dds::Qos q = dds::qos::stream_writer();
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  ASSERT_TRUE(dds_qget_reliability(q.get(), &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(blocking, DDS_SECS(2));
  dds_durability_kind_t dur;
  ASSERT_TRUE(dds_qget_durability(q.get(), &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t hist;
  int32_t depth;
  ASSERT_TRUE(dds_qget_history(q.get(), &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_ALL);
  dds_duration_t cleanup;
  dds_history_kind_t ds_hist;
  int32_t ds_depth, a, b, c;
  ASSERT_TRUE(dds_qget_durability_service(q.get(), &cleanup, &ds_hist, &ds_depth, &a, &b, &c));
  EXPECT_EQ(ds_hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(ds_depth, dds::qos::kReplayDepth);
  ASSERT_TRUE(dds_qget_durability_service(dds::qos::window_writer().get(), &cleanup, &ds_hist, &ds_depth, &a, &b, &c));
  EXPECT_EQ(ds_depth, dds::qos::kWindowReplayDepth);

  ASSERT_TRUE(dds_qget_history(dds::qos::latest_reader().get(), &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  ASSERT_TRUE(dds_qget_durability(dds::qos::command().get(), &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_VOLATILE);
  ASSERT_TRUE(dds_qget_history(dds::qos::lockstep().get(), &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_ALL);
  // Copies are deep and independent.
  dds::Qos copy = q;
  copy.best_effort();
  ASSERT_TRUE(dds_qget_reliability(q.get(), &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
}

TEST(DdsLayer, CheckTurnsNegativeCodesIntoExceptions) {
  EXPECT_EQ(dds::check(5, "ok"), 5);
  try {
    dds::check(DDS_RETCODE_BAD_PARAMETER, "dds_something");
    FAIL();
  } catch (const dds::DdsError& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
    EXPECT_NE(std::string(e.what()).find("dds_something"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(dds_strretcode(DDS_RETCODE_BAD_PARAMETER)), std::string::npos);
  }
}

TEST(DdsLayer, ErrorPathsThrowAndLeakNothing) {
  // An invalid configuration is refused when the domain is created.
  EXPECT_THROW(dds::Participant(kDomain - 1, "<CycloneDDS><Domain><NoSuchElement/></Domain></CycloneDDS>"),
               dds::DdsError);
  // A writer whose QoS is inconsistent (KEEP_LAST depth 0) is refused.
  dds::Participant p(kDomain, loopback());
  dds::Topic<phm_FeatureSample> topic(p);
  dds::Qos bad;
  bad.keep_last(0);
  EXPECT_THROW(dds::Writer<phm_FeatureSample>(p, topic, bad), dds::DdsError);
  // Moving an entity transfers ownership; the moved-from handle is empty and deletes nothing.
  dds::GuardCondition g(p);
  const dds_entity_t h = g.handle();
  dds::GuardCondition moved(std::move(g));
  EXPECT_EQ(moved.handle(), h);
  moved.set(true);
  EXPECT_TRUE(moved.triggered());
  // The waitset wakes for the guard condition at once.
  dds::WaitSet ws(p);
  ws.attach(moved.handle(), 42);
  const auto fired = ws.wait(std::chrono::seconds(5));
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0], 42);
}

TEST(ServiceDdsConfig, AppendsAFixedWriterHistoryThatCycloneAccepts) {
  const std::string fragment16 =
      "<Internal><Watermarks><WhcHigh>16384KiB</WhcHigh><WhcHighInit>16384KiB</WhcHighInit>"
      "<WhcAdaptive>false</WhcAdaptive></Watermarks></Internal>";
  service::CommonOptions o;
  o.dds_config = loopback();
  const std::string c = service::service_dds_config(o);
  EXPECT_EQ(c, loopback() + "," + fragment16);
  // Cyclone parses the whole (an unknown element or a bad size would refuse the domain).
  const dds_entity_t d = dds_create_domain(kDomain - 2, c.c_str());
  EXPECT_GT(d, 0) << dds_strretcode(d);
  if (d > 0) dds_delete(d);
  o.max_unacked_kib = 0;  // Cyclone's default: the configuration as given
  EXPECT_EQ(service::service_dds_config(o), loopback());
  // Without --dds-config, CYCLONEDDS_URI is the base.
  o.dds_config.clear();
  o.max_unacked_kib = 64;
  const char* saved = std::getenv("CYCLONEDDS_URI");
  const std::string saved_value = saved ? saved : "";
  ::setenv("CYCLONEDDS_URI", "file://elsewhere.xml", 1);
  EXPECT_EQ(service::service_dds_config(o),
            "file://elsewhere.xml,<Internal><Watermarks><WhcHigh>64KiB</WhcHigh><WhcHighInit>64KiB</WhcHighInit>"
            "<WhcAdaptive>false</WhcAdaptive></Watermarks></Internal>");
  ::unsetenv("CYCLONEDDS_URI");
  o.max_unacked_kib = 16384;
  EXPECT_EQ(service::service_dds_config(o), fragment16);
  o.max_unacked_kib = 0;
  EXPECT_EQ(service::service_dds_config(o), "");
  if (saved) ::setenv("CYCLONEDDS_URI", saved_value.c_str(), 1);
}

TEST(ServiceDdsConfig, WriteBatchIsAddedToTheFragmentAndCycloneAcceptsIt) {
  service::CommonOptions o;
  o.dds_config = loopback();
  o.write_batch = true;
  const std::string c = service::service_dds_config(o);
  EXPECT_EQ(c, loopback() +
                   ",<Internal><Watermarks><WhcHigh>16384KiB</WhcHigh><WhcHighInit>16384KiB</WhcHighInit>"
                   "<WhcAdaptive>false</WhcAdaptive></Watermarks><WriteBatch>true</WriteBatch></Internal>");
  const dds_entity_t d = dds_create_domain(kDomain - 3, c.c_str());
  EXPECT_GT(d, 0) << dds_strretcode(d);
  if (d > 0) dds_delete(d);
  o.max_unacked_kib = 0;
  EXPECT_EQ(service::service_dds_config(o), loopback() + ",<Internal><WriteBatch>true</WriteBatch></Internal>");
}

TEST(IdlUtil, BoundedStringsRefuseWhatDoesNotFit) {
  phm_FeatureSample s{};
  // string<kMaxIdLength = 64>: 64 characters and the terminator.
  EXPECT_TRUE(idl::set_string(s.actuator_id, std::string(64, 'x')));
  EXPECT_FALSE(idl::set_string(s.actuator_id, std::string(65, 'y')));
  EXPECT_EQ(idl::get_string(s.actuator_id), std::string(64, 'x'));
  char unterminated[4] = {'a', 'b', 'c', 'd'};
  EXPECT_EQ(idl::get_string(unterminated), "abcd");
}

TEST(StateStore, KeepsValuesAcrossReopenAndRollsBackOnError) {
  const auto dir = std::filesystem::temp_directory_path() / ("phm-store-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    state::StateStore s(dir / "t.db");
    s.put("ns", "k", std::string("v\0w", 3));
    s.mark_processed("ns", "ema", 7);
    EXPECT_THROW(s.transaction([&] {
      s.put("ns", "k", "changed");
      s.mark_processed("ns", "ema", 8);
      throw std::runtime_error("crash in the middle");
    }),
                 std::runtime_error);
  }
  state::StateStore s(dir / "t.db");
  EXPECT_EQ(s.get("ns", "k"), std::optional<std::string>(std::string("v\0w", 3)));
  EXPECT_TRUE(s.processed("ns", "ema", 7));
  EXPECT_FALSE(s.processed("ns", "ema", 8)) << "the rolled-back transaction left a trace";
  EXPECT_FALSE(s.get("other", "k").has_value());
  s.erase("ns", "k");
  EXPECT_FALSE(s.get("ns", "k").has_value());
  EXPECT_THROW(state::StateStore(dir / "no/such/dir/t.db"), state::StateStoreError);
  std::filesystem::remove_all(dir);
}

// The statements are prepared once and kept: each use must leave its statement reset, or a read that
// returned a row would keep its snapshot (WAL mode) and the next bind on it would fail.
TEST(StateStore, KeptStatementsEndTheirReadsAndSeeAnotherConnectionsCommits) {
  const auto dir = std::filesystem::temp_directory_path() / ("phm-store-kept-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  state::StateStore writer(dir / "t.db");
  state::StateStore reader(dir / "t.db");
  for (int i = 0; i < 3; ++i) {
    writer.transaction([&] {
      writer.put("ns", "k", std::to_string(i));
      writer.put("ns", "k" + std::to_string(i), "row");
      writer.mark_processed("ns", "ema", static_cast<uint64_t>(i));
    });
    EXPECT_EQ(reader.get("ns", "k"), std::optional<std::string>(std::to_string(i)));
    EXPECT_EQ(reader.list("ns").size(), static_cast<std::size_t>(i + 2));
    EXPECT_TRUE(reader.processed("ns", "ema", static_cast<uint64_t>(i)));
  }
  // A transaction that throws rolls back through the kept ROLLBACK; the statements go on.
  EXPECT_THROW(writer.transaction([&] {
    writer.put("ns", "k", "rolled back");
    throw std::runtime_error("crash in the middle");
  }),
               std::runtime_error);
  EXPECT_EQ(reader.get("ns", "k"), std::optional<std::string>("2"));
  writer.put("ns", "k", "after");
  EXPECT_EQ(reader.get("ns", "k"), std::optional<std::string>("after"));
  // A store moved from keeps nothing; the one moved to goes on with the statements.
  state::StateStore moved(std::move(writer));
  moved.put("ns", "k", "moved");
  EXPECT_EQ(reader.get("ns", "k"), std::optional<std::string>("moved"));
  std::filesystem::remove_all(dir);
}

// publish_output: an output held back longer than --max-held-back ends the process with kExitHeldBack
// (75) for its supervisor to restart it, instead of waiting for ever (docs/reliability.md, "What stays
// unbounded"). What holds it back here is a full bounded reader of the same participant, which makes
// Cyclone's write wait for room and time out after the writer's max_blocking_time (2 s).
TEST(PublishOutputDeathTest, AnOutputHeldBackLongerThanTheLimitExitsForARestart) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        service::setup_logging("phm-test", "warn");
        service::CommonOptions o;
        o.domain = 228;  // this test's own domain: the child's traffic stays in the child
        o.dds_config = loopback();
        o.instance = "held";
        o.max_held_back_s = 1.0;
        service::ShutdownSignals signals;
        service::ServiceRuntime rt("phm-test", o, signals);
        dds::Qos full_qos = dds::TopicTraits<phm_FeatureSample>::reader_qos();
        full_qos.resource_limits(1, DDS_LENGTH_UNLIMITED, 1);
        dds::Subscription<phm_FeatureSample> full(rt.participant(), full_qos);  // never taken
        dds::Publisher<phm_FeatureSample> pub(rt.participant());
        phm_FeatureSample s{};
        idl::set_string(s.actuator_id, "ema_held");
        for (uint64_t k = 1; k <= 1000; ++k) {
          s.test_id = k;
          service::publish_output(rt, pub, s);
        }
        std::exit(0);  // never held back: the expectation fails
      },
      ::testing::ExitedWithCode(service::kExitHeldBack), "held the writer back for [0-9.]+ s");
}

}  // namespace
}  // namespace phm
