// bus_roundtrip_test.cpp: every topic of phm.idl crosses process boundaries on loopback.
//
// For each topic: (1) a phm-probe process publishes a sample and the test process receives it with
// the same field values; (2) the test process publishes and a phm-probe process, waiting for that
// exact sample (--match), exits 0 only if it received it; (3) process to process, two phm-probe
// children. Also proves the state topics' late-joiner contract: a dashboard that joins after the
// writer published still gets the last sample of every actuator.
#include "harness.hpp"

#include "phm/common/topic_registry.hpp"

#include <algorithm>

namespace phm::testing {
namespace {

// One representative sample per topic, as JSON (sequences included where the type has them).
nlohmann::json sample_for(std::string_view topic, int n) {
  const std::string id = "ema_t" + std::to_string(n);
  if (topic == "phm_test_command") {
    return {{"surface_id", "aileron_l"},
            {"test_id", 7 + n},
            {"kind", 1},
            {"monitored_actuator", id},
            {"opposing_actuator", "ema_x"},
            {"flight_hours", 12.5},
            {"ambient_temp_c", -3.0},
            {"seed", 99},
            {"mission", 4},
            {"segments",
             {{{"phase", 2},
               {"duration_h", 1.2},
               {"ambient_start_c", -54.0},
               {"ambient_end_c", -54.0},
               {"load_fraction", 0.1},
               {"mission", 4}}}}};
  }
  if (topic == "phm_phase_currents") {
    return {{"actuator_id", id},
            {"test_id", 7 + n},
            {"flight_hours", 3.25},
            {"sample_rate_hz", 10000.0},
            {"i_a", {1.0, 2.0, -3.0}},
            {"i_b", {0.5, -1.0, 0.5}},
            {"i_c", {-1.5, -1.0, 2.5}},
            {"v_a", {10.0, 11.0, 12.0}},
            {"v_b", {1.0, 2.0, 3.0}},
            {"v_c", {-11.0, -13.0, -15.0}},
            {"ihat_a", {1.0, 2.0, -3.0}},
            {"ihat_b", {0.5, -1.0, 0.5}},
            {"ihat_c", {-1.5, -1.0, 2.5}},
            {"surface_id", "aileron_l"},
            {"role", 0}};
  }
  if (topic == "phm_force") {
    return {{"actuator_id", id},         {"test_id", 7 + n},         {"step", 42},
            {"time_s", 0.042},           {"force_n", -1234.5},       {"rod_position_m", 0.0012},
            {"rod_velocity_m_s", 0.003}, {"surface_id", "aileron_l"}};
  }
  if (topic == "phm_feature") {
    return {
        {"actuator_id", id}, {"test_id", 7 + n}, {"flight_hours", 3.25}, {"f1", 5.5},      {"f2", 0.1},
        {"f3", 0.05},        {"fv", 0.001},      {"i_neg_a", 0.02},      {"i_pos_a", 7.7}, {"neg_seq_ratio", 0.0026},
        {"z_neg_ohm", 1.5}};
  }
  if (topic == "phm_anomaly") {
    return {{"actuator_id", id},  {"test_id", 7 + n}, {"flight_hours", 3.25},
            {"confidence", 0.97}, {"detected", true}, {"detection_flight_hours", 3.0},
            {"detector", "data"}, {"feature", "f1"}};
  }
  if (topic == "phm_rul") {
    return {{"actuator_id", id},  {"test_id", 7 + n},   {"flight_hours", 3.25}, {"rul_p05_h", 100.0},
            {"rul_p50_h", 150.0}, {"rul_p95_h", 210.0}, {"valid", true},        {"eol_p50_h", 153.25},
            {"model_a", 5.0},     {"model_b", 1e-5},    {"model_c", 0.01},      {"model_d", 0.02},
            {"threshold", 9.0},   {"feature", "f1"}};
  }
  if (topic == "phm_service_status") {
    return {{"service", "phm-test"},
            {"instance", id},
            {"state", 2},
            {"received", 10},
            {"rejected", 1},
            {"published", 9},
            {"last_rejection", "non_finite_sample: i_a[3]"},
            {"pid", 1234},
            {"uptime_s", 1.5},
            {"host", "localhost"}};
  }
  return {{"actuator_id", id},      {"test_id", 7 + n},
          {"flight_hours", 3.25},   {"fault_ratio_a", 0.1},
          {"fault_ratio_b", 0.0},   {"fault_ratio_c", 0.0},
          {"magnet_health", 1.0},   {"transmission_efficiency_factor", 1.0},
          {"winding_temp_c", 41.5}, {"aborted", false},
          {"abort_reason", ""}};
}

// The JSON view of what arrived must hold every field that was sent, with the same value.
void expect_fields_equal(const nlohmann::json& sent, const nlohmann::json& got) {
  for (const auto& [k, v] : sent.items()) {
    ASSERT_TRUE(got.contains(k)) << k;
    if (v.is_number_float() || (v.is_array() && !v.empty() && v[0].is_number_float())) {
      EXPECT_EQ(nlohmann::json(v).dump(), got.at(k).dump()) << k;  // floats of the sample survive exactly
    } else {
      EXPECT_EQ(v, got.at(k)) << k;
    }
  }
}

class BusRoundTrip : public ::testing::TestWithParam<std::string_view> {};

TEST_P(BusRoundTrip, SampleFromAnotherProcessArrivesIntact) {
  TestBus bus;
  const std::string topic(GetParam());
  const nlohmann::json sent = sample_for(topic, 1);
  dds::with_topic_type(topic, [&]<typename T>() {
    dds::Subscription<T> sub(bus.participant());
    ChildProcess& pub = bus.start("phm-probe",
                                  {"--log-level", "warn", "publish", "--topic", topic, "--json", sent.dump()});
    // Pick our sample by its key (the probe's own heartbeat is on phm_service_status too).
    const char* key = sent.contains("actuator_id") ? "actuator_id"
                      : sent.contains("service")   ? "service"
                                                   : "surface_id";
    auto ours = [&](const nlohmann::json& j) { return j.at(key) == sent.at(key); };
    const auto got = collect<T>(
        sub, std::chrono::seconds(10), [&](const auto& v) { return std::any_of(v.begin(), v.end(), ours); },
        bus.participant());
    const auto it = std::find_if(got.begin(), got.end(), ours);
    ASSERT_NE(it, got.end()) << "nothing received on " << topic;
    expect_fields_equal(sent, *it);
    EXPECT_EQ(pub.wait(std::chrono::seconds(10)), std::optional<int>(0));
  });
}

TEST_P(BusRoundTrip, SampleToAnotherProcessArrivesIntact) {
  TestBus bus;
  const std::string topic(GetParam());
  const nlohmann::json sent = sample_for(topic, 2);
  // The receiving process exits 0 only when a sample equal to `sent` in every field arrived.
  ChildProcess& exp = bus.start("phm-probe", {"--log-level", "warn", "expect", "--topic", topic, "--count", "1",
                                              "--timeout", "10", "--match", sent.dump()});
  dds::with_topic_type(topic, [&]<typename T>() {
    dds::Publisher<T> pub(bus.participant());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (pub.writer().matched_readers() == 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_GT(pub.writer().matched_readers(), 0u);
    json_io::SampleHolder<T> h;
    json_io::from_json(sent, h);
    pub.write(h.sample);
    EXPECT_EQ(exp.wait(std::chrono::seconds(10)), std::optional<int>(0));
  });
}

TEST_P(BusRoundTrip, ProcessToProcess) {
  TestBus bus;
  const std::string topic(GetParam());
  const nlohmann::json sent = sample_for(topic, 3);
  ChildProcess& exp = bus.start("phm-probe", {"--log-level", "warn", "expect", "--topic", topic, "--count", "1",
                                              "--timeout", "10", "--match", sent.dump()});
  ChildProcess& pub = bus.start("phm-probe", {"--log-level", "warn", "publish", "--topic", topic, "--json", sent.dump(),
                                              "--wait-readers", "1"});
  EXPECT_EQ(exp.wait(std::chrono::seconds(12)), std::optional<int>(0));
  EXPECT_EQ(pub.wait(std::chrono::seconds(12)), std::optional<int>(0));
}

INSTANTIATE_TEST_SUITE_P(EveryTopic, BusRoundTrip, ::testing::ValuesIn(dds::kAllTopics),
                         [](const auto& info) { return std::string(info.param); });

// A dashboard joining late gets the newest sample of every actuator from the state topics.
TEST(LateJoiner, GetsTheLastSampleOfEveryActuator) {
  TestBus bus;
  dds::Publisher<phm_RulEstimate> pub(bus.participant());
  for (int a = 0; a < 5; ++a) {
    for (int k = 1; k <= 40; ++k) {  // more than the replay depth per actuator
      json_io::SampleHolder<phm_RulEstimate> h;
      nlohmann::json j = sample_for("phm_rul", a);
      j["test_id"] = k;
      json_io::from_json(j, h);
      pub.write(h.sample);
    }
  }
  ChildProcess& dash = bus.start("phm-probe", {"--log-level", "warn", "expect", "--topic", "phm_rul", "--latest",
                                               "--count", "5", "--timeout", "10"});
  EXPECT_EQ(dash.wait(std::chrono::seconds(12)), std::optional<int>(0));
  // And in-process, the newest sample of each actuator is the one with test id 40.
  dds::Subscription<phm_RulEstimate> sub(bus.participant(), dds::qos::latest_reader());
  std::vector<std::string> ids;
  for (int a = 0; a < 5; ++a) ids.push_back("ema_t" + std::to_string(a));
  const auto newest = newest_per_key(sub, ids, 40, std::chrono::seconds(5), bus.participant());
  for (const std::string& id : ids) EXPECT_EQ(newest.count(id) ? newest.at(id) : 0u, 40u) << id;
}

}  // namespace
}  // namespace phm::testing
