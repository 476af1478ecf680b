// fleet_model_test.cpp: the dashboard's pure core (services/dashboard/core): the fleet model's order
// by urgency, its bounded histories, its health states, bad samples counted with a reason (never a
// crash), the Prometheus exposition's content, and the live-update hub's bounds.
#include "phm/dashboard/fleet_model.hpp"
#include "phm/dashboard/event_hub.hpp"
#include "samples.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <thread>

namespace phm::dashboard {
namespace {

namespace s = phm::testing::samples;
const Clock::time_point kT0 = Clock::time_point(std::chrono::seconds(1'800'000'000));

std::vector<std::string> order(const FleetModel& m) {
  std::vector<std::string> ids;
  for (const ActuatorState* a : m.actuators_by_urgency()) ids.push_back(a->actuator_id);
  return ids;
}

TEST(FleetModel, SortsByUrgencyLowestValidMedianFirstThenDetectedThenHealthyEachById) {
  FleetModel m;
  ASSERT_TRUE(m.apply(s::feature("ema_h2", 1, 10.0, 0.01), kT0).accepted);
  ASSERT_TRUE(m.apply(s::feature("ema_h1", 1, 10.0, 0.01), kT0).accepted);
  ASSERT_TRUE(m.apply(s::anomaly("ema_det", 1, 10.0, 0.9, true, 9.0), kT0).accepted);
  ASSERT_TRUE(m.apply(s::rul("ema_far", 1, 10.0, 80.0, 100.0, 140.0), kT0).accepted);
  ASSERT_TRUE(m.apply(s::rul("ema_near", 1, 10.0, 20.0, 30.0, 45.0), kT0).accepted);
  // An invalid estimate does not rank by its (meaningless) median; detected, it ranks as detected.
  ASSERT_TRUE(m.apply(s::rul("ema_inv", 1, 10.0, 1.0, 2.0, 3.0, false), kT0).accepted);
  ASSERT_TRUE(m.apply(s::anomaly("ema_inv", 1, 10.0, 0.95, true, 8.0), kT0).accepted);
  EXPECT_EQ(order(m), (std::vector<std::string>{"ema_near", "ema_far", "ema_det", "ema_inv", "ema_h1", "ema_h2"}));

  const nlohmann::json fleet = m.fleet_json(kT0);
  ASSERT_EQ(fleet["actuators"].size(), 6u);
  EXPECT_EQ(fleet["actuators"][0]["actuator_id"], "ema_near");
  EXPECT_EQ(fleet["actuators"][0]["rul_p50_h"], 30.0);
  EXPECT_EQ(fleet["actuators"][0]["state"], "near_end_of_life");  // p05 20 <= near_eol_h 50
  EXPECT_EQ(fleet["actuators"][1]["state"], "detected");          // p05 80 > 50
  EXPECT_EQ(fleet["actuators"][3]["rul_p50_h"], nullptr);         // invalid: no percentiles shown
  EXPECT_EQ(fleet["actuators"][4]["state"], "healthy");

  // A new estimate moves a row.
  ASSERT_TRUE(m.apply(s::rul("ema_far", 2, 11.0, 5.0, 10.0, 20.0), kT0).accepted);
  EXPECT_EQ(order(m).front(), "ema_far");
}

TEST(FleetModel, KeepsABoundedHistoryPerActuatorAndSeriesNewestLast) {
  ModelOptions o;
  o.history_size = 5;
  FleetModel m(o);
  for (uint64_t t = 1; t <= 12; ++t) {
    ASSERT_TRUE(m.apply(s::feature("ema_1", t, 1.0 * t, 0.001 * t), kT0).accepted);
    ASSERT_TRUE(m.apply(s::anomaly("ema_1", t, 1.0 * t, 0.05 * t, t >= 10, 10.0), kT0).accepted);
    if (t >= 10) {
      ASSERT_TRUE(m.apply(s::rul("ema_1", t, 1.0 * t, 10.0, 20.0, 30.0), kT0).accepted);
    }
  }
  const ActuatorState* a = m.find("ema_1");
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->features.size(), 5u);
  EXPECT_EQ(a->features.front().test_id, 8u);
  EXPECT_EQ(a->features.back().test_id, 12u);
  EXPECT_EQ(a->anomalies.size(), 5u);
  EXPECT_EQ(a->ruls.size(), 3u);

  const auto j = m.actuator_json("ema_1", kT0);
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["history_size"], 5);
  EXPECT_EQ((*j)["feature"]["name"], "fv");  // the prognosis's feature
  EXPECT_EQ((*j)["feature"]["threshold"], 0.05);
  ASSERT_EQ((*j)["feature"]["rows"].size(), 5u);
  EXPECT_EQ((*j)["feature"]["rows"][4][0], 12);
  EXPECT_DOUBLE_EQ((*j)["feature"]["rows"][4][2].get<double>(), 0.012);
  EXPECT_EQ((*j)["row"]["detection_flight_hours"], 10.0);
  // ?points=2: the newest two of each series; another feature by name.
  const auto tail = m.actuator_json("ema_1", kT0, "f1", 2);
  ASSERT_EQ((*tail)["feature"]["rows"].size(), 2u);
  EXPECT_EQ((*tail)["feature"]["name"], "f1");
  EXPECT_EQ((*tail)["feature"]["rows"][0][0], 11);
  EXPECT_EQ((*tail)["rul"]["rows"].size(), 2u);
  EXPECT_FALSE(m.actuator_json("nobody", kT0));
}

TEST(FleetModel, RejectsBadSamplesWithAReasonAndKeepsItsState) {
  ModelOptions o;
  o.max_actuators = 2;
  FleetModel m(o);
  ASSERT_TRUE(m.apply(s::feature("ema_1", 5, 10.0, 0.01), kT0).accepted);
  ASSERT_TRUE(m.apply(s::anomaly("ema_1", 5, 10.0, 0.2, false), kT0).accepted);
  ASSERT_TRUE(m.apply(s::rul("ema_1", 5, 10.0, 1.0, 2.0, 3.0), kT0).accepted);

  std::vector<Applied> bad;
  bad.push_back(m.apply(s::feature("", 6, 10.0, 0.01), kT0));
  bad.push_back(m.apply(s::feature("ema\x01x", 6, 10.0, 0.01), kT0));
  bad.push_back(m.apply(s::feature("ema\xff", 6, 10.0, 0.01), kT0));
  bad.push_back(m.apply(s::feature("ema 1", 6, 10.0, 0.01), kT0));
  bad.push_back(m.apply(s::feature("ema_1", 6, NAN, 0.01), kT0));
  bad.push_back(m.apply(s::feature("ema_1", 6, -1.0, 0.01), kT0));
  bad.push_back(m.apply(s::feature("ema_1", 5, 11.0, 0.01), kT0));  // a duplicate test id
  bad.push_back(m.apply(s::feature("ema_1", 4, 11.0, 0.01), kT0));  // an older one
  bad.push_back(m.apply(s::anomaly("ema_1", 6, 10.0, 1.5, true), kT0));
  bad.push_back(m.apply(s::anomaly("ema_1", 6, 10.0, NAN, true), kT0));
  bad.push_back(m.apply(s::anomaly("ema_1", 6, 10.0, -0.1, true), kT0));
  bad.push_back(m.apply(s::rul("ema_1", 6, 10.0, 3.0, 2.0, 1.0), kT0));  // p05 > p50 > p95
  bad.push_back(m.apply(s::rul("ema_1", 6, 10.0, NAN, 2.0, 3.0), kT0));
  bad.push_back(m.apply(s::rul("ema_1", 6, INFINITY, 1.0, 2.0, 3.0), kT0));
  ASSERT_TRUE(m.apply(s::feature("ema_2", 1, 1.0, 0.01), kT0).accepted);
  bad.push_back(m.apply(s::feature("ema_3", 1, 1.0, 0.01), kT0));  // beyond max_actuators
  bad.push_back(m.apply(s::status("", "i", phm_ACTIVE, 0, 0, 0), kT0));
  bad.push_back(m.apply(s::command("", "ema_1", "ema_2", 1), kT0));
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(bad[i].accepted) << i;
    EXPECT_FALSE(bad[i].reason.empty()) << i;
    EXPECT_TRUE(bad[i].event.is_null()) << i;
  }
  EXPECT_EQ(m.actuator_count(), 2u);
  EXPECT_TRUE(valid_actuator_id("ema/1"));  // printable ASCII, as the processing services accept
  EXPECT_FALSE(valid_actuator_id(std::string(65, 'a')));
  const ActuatorState* a = m.find("ema_1");
  EXPECT_EQ(a->features.size(), 1u);
  EXPECT_EQ(a->anomalies.size(), 1u);
  EXPECT_EQ(a->ruls.size(), 1u);
  EXPECT_DOUBLE_EQ(a->flight_hours, 10.0);
  // A valid: false estimate may carry anything: it is shown as no estimate.
  EXPECT_TRUE(m.apply(s::rul("ema_1", 7, 10.0, NAN, NAN, NAN, false), kT0).accepted);
  // A NaN fv (no voltage sensor) is a normal feature, shown as null.
  const Applied nan_fv = m.apply(s::feature("ema_2", 2, 2.0, NAN), kT0);
  EXPECT_TRUE(nan_fv.accepted);
  EXPECT_EQ(nan_fv.event["row"]["feature"], "f1");

  // Free text that is not UTF-8 is dumped with replacements, not thrown on.
  ASSERT_TRUE(m.apply(s::status("phm-feature", "i\xff", phm_ACTIVE, 1, 2, 3, "bad \xc3("), kT0).accepted);
  std::string text;
  EXPECT_NO_THROW(text = dump_json(m.fleet_json(kT0)));
  EXPECT_NE(text.find("phm-feature"), std::string::npos);
  EXPECT_NO_THROW(m.metrics_text(kT0, {}));
}

TEST(FleetModel, ShowsTheSurfaceFromTestCommandsAndServicesUpOnlyWhileTheirHeartbeatIsRecent) {
  ModelOptions o;
  o.service_stale_s = 5.0;
  o.max_services = 2;
  FleetModel m(o);
  ASSERT_TRUE(m.apply(s::feature("ema_l1", 1, 1.0, 0.01), kT0).accepted);
  ASSERT_TRUE(m.apply(s::command("aileron_l", "ema_l1", "ema_l2", 1), kT0).accepted);
  EXPECT_EQ(m.find("ema_l1")->surface_id, "aileron_l");
  ASSERT_TRUE(m.apply(s::feature("ema_l2", 1, 1.0, 0.01), kT0).accepted);
  EXPECT_EQ(m.find("ema_l2")->surface_id, "aileron_l");  // known before its first sample

  ASSERT_TRUE(m.apply(s::status("phm-feature", "a", phm_ACTIVE, 10, 1, 9, "window too long"), kT0).accepted);
  auto svc = m.fleet_json(kT0)["services"];
  ASSERT_EQ(svc.size(), 1u);
  EXPECT_EQ(svc[0]["up"], true);
  EXPECT_EQ(svc[0]["rejected"], 1);
  EXPECT_EQ(svc[0]["last_rejection"], "window too long");
  EXPECT_EQ(m.fleet_json(kT0 + std::chrono::seconds(6))["services"][0]["up"], false);  // silent
  ASSERT_TRUE(m.apply(s::status("phm-anomaly", "a", phm_ACTIVE, 1, 0, 1), kT0).accepted);
  // Full: a third instance is refused while none is gone, and evicts the gone one once there is.
  EXPECT_FALSE(m.apply(s::status("phm-rul", "a", phm_ACTIVE, 1, 0, 1), kT0).accepted);
  ASSERT_TRUE(m.service_gone("phm-feature", "a", kT0).accepted);
  EXPECT_EQ(m.fleet_json(kT0)["services"][1]["up"], false);
  EXPECT_TRUE(m.apply(s::status("phm-rul", "a", phm_ACTIVE, 1, 0, 1), kT0).accepted);
  svc = m.fleet_json(kT0)["services"];
  ASSERT_EQ(svc.size(), 2u);
  EXPECT_EQ(svc[0]["service"], "phm-anomaly");
  EXPECT_EQ(svc[1]["service"], "phm-rul");
}

TEST(FleetModel, MetricsCarryEveryInstanceAndTheLatestValidPercentilesWithEscapedLabels) {
  FleetModel m;
  ASSERT_TRUE(m.apply(s::status("phm-prognostics", "host\"1\\\n", phm_ACTIVE, 7, 2, 5), kT0).accepted);
  ASSERT_TRUE(m.apply(s::rul("ema_1", 1, 100.0, 12.5, 25.0, 50.0), kT0).accepted);
  ASSERT_TRUE(m.apply(s::anomaly("ema_1", 1, 100.0, 0.875, true, 90.0), kT0).accepted);
  ASSERT_TRUE(m.apply(s::rul("ema_2", 1, 100.0, 1.0, 2.0, 3.0, false), kT0).accepted);
  HttpStats h;
  h.responses_by_status[200] = 3;
  h.responses_by_status[404] = 1;
  const std::string t = m.metrics_text(kT0, h);
  const std::string svc = R"({service="phm-prognostics",instance="host\"1\\\n"})";
  EXPECT_NE(t.find("phm_service_up" + svc + " 1\n"), std::string::npos) << t;
  EXPECT_NE(t.find("phm_service_received_total" + svc + " 7\n"), std::string::npos);
  EXPECT_NE(t.find("phm_service_rejected_total" + svc + " 2\n"), std::string::npos);
  EXPECT_NE(t.find("phm_service_published_total" + svc + " 5\n"), std::string::npos);
  EXPECT_NE(t.find("phm_actuator_rul_seconds{actuator=\"ema_1\",percentile=\"5\"} 45000\n"), std::string::npos);
  EXPECT_NE(t.find("phm_actuator_rul_seconds{actuator=\"ema_1\",percentile=\"50\"} 90000\n"), std::string::npos);
  EXPECT_NE(t.find("phm_actuator_rul_seconds{actuator=\"ema_1\",percentile=\"95\"} 180000\n"), std::string::npos);
  EXPECT_EQ(t.find("phm_actuator_rul_seconds{actuator=\"ema_2\""), std::string::npos);  // not valid
  EXPECT_NE(t.find("phm_actuator_rul_valid{actuator=\"ema_2\"} 0\n"), std::string::npos);
  EXPECT_NE(t.find("phm_actuator_anomaly_confidence{actuator=\"ema_1\"} 0.875\n"), std::string::npos);
  EXPECT_NE(t.find("phm_dashboard_http_responses_total{code=\"404\"} 1\n"), std::string::npos);
  // Every sample line belongs to a family announced by # TYPE before it.
  std::set<std::string> typed;
  std::istringstream in(t);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# TYPE ", 0) == 0) {
      typed.insert(line.substr(7, line.find(' ', 7) - 7));
    } else if (!line.empty() && line[0] != '#') {
      EXPECT_TRUE(typed.count(line.substr(0, line.find_first_of("{ ")))) << line;
    }
  }
}

TEST(EventHub, QueuesEveryEventInOrderAndClosesAClientThatStopsReading) {
  EventHub hub({.max_clients = 2, .queue_depth = 3});
  auto a = hub.subscribe(std::make_shared<const std::string>("snap"));
  auto b = hub.subscribe(nullptr);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(hub.subscribe(nullptr), nullptr);  // max_clients
  hub.publish(std::make_shared<const std::string>("1"));
  hub.publish(std::make_shared<const std::string>("2"));
  auto got = hub.next(a, std::chrono::milliseconds(0));
  ASSERT_TRUE(got);
  ASSERT_EQ(got->size(), 3u);
  EXPECT_EQ(*(*got)[0], "snap");
  EXPECT_EQ(*(*got)[2], "2");
  // b never reads: its fourth pending event would exceed queue_depth 3, so it is closed.
  hub.publish(std::make_shared<const std::string>("3"));
  hub.publish(std::make_shared<const std::string>("4"));
  EXPECT_FALSE(hub.next(b, std::chrono::milliseconds(0)));
  got = hub.next(a, std::chrono::milliseconds(0));
  ASSERT_TRUE(got);
  EXPECT_EQ(got->size(), 2u);
  const EventHub::Stats st = hub.stats();
  EXPECT_EQ(st.clients, 1u);
  EXPECT_EQ(st.dropped, 1u);
  EXPECT_EQ(st.refused, 1u);
  EXPECT_EQ(st.published, 4u);
  EXPECT_TRUE(hub.subscribe(nullptr));  // room again
}

TEST(EventHub, CloseWakesAWaitingClientAtOnce) {
  EventHub hub({});
  auto c = hub.subscribe(nullptr);
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    hub.close();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(hub.next(c, std::chrono::seconds(10)));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  closer.join();
  EXPECT_EQ(hub.subscribe(nullptr), nullptr);
  EXPECT_EQ(format_sse("update", "{}"), "event: update\ndata: {}\n\n");
}

}  // namespace
}  // namespace phm::dashboard
