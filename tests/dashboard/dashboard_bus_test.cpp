// dashboard_bus_test.cpp: phm-dashboard as a real process on loopback DDS (its own domain), HTTP on
// 127.0.0.1. The test process publishes on the topics the dashboard reads and checks what comes out:
//  - a dashboard started after the samples were published shows the last sample of every actuator
//    (transient-local), with the values published;
//  - /api/fleet and /api/actuators/{id} carry the published values, the history bounded by history_size;
//  - a sample published while a live stream (/events) is open reaches it within a second;
//  - /metrics passes `promtool check metrics` and carries the published percentiles, and a real
//    Prometheus server scraping it on loopback answers a query with the published median;
//  - bad requests (unknown or malformed ids, bad queries, other methods, a huge path or header, a
//    request that is not HTTP, clients that vanish mid-stream) get a 4xx or a closed connection, are
//    counted, and the dashboard keeps serving; bad samples on the bus are counted as rejected;
//  - SIGTERM ends it with exit code 0.
#include "dashboard_process.hpp"
#include "samples.hpp"

#include <cstdio>

namespace phm::testing {
namespace {

namespace s = samples;
using namespace std::chrono_literals;

TEST(DashboardBus, ALateDashboardShowsTheLastSampleOfEveryActuatorWithThePublishedValues) {
  TestBus bus;
  BusInputs in(bus.participant());
  for (uint64_t t = 1; t <= 3; ++t) {
    in.feature.write(s::feature("ema_a", t, 10.0 * t, 0.01 * t));
    in.anomaly.write(s::anomaly("ema_a", t, 10.0 * t, 0.3 * t, t >= 2, 20.0));
    in.feature.write(s::feature("ema_b", t, 5.0 * t, 0.001));
  }
  in.rul.write(s::rul("ema_a", 3, 30.0, 41.5, 77.25, 120.0));
  const int port = start_dashboard(bus);
  ASSERT_GT(port, 0);
  const auto fleet = poll_json(port, "/api/fleet", [](const nlohmann::json& j) {
    const auto* a = find_row(j, "ema_a");
    const auto* b = find_row(j, "ema_b");
    return a && b && (*a)["last_test_id"] == 3 && (*a)["rul_valid"] == true && (*b)["last_test_id"] == 3;
  });
  ASSERT_EQ(fleet["actuators"].size(), 2u) << fleet.dump();
  const auto& a = fleet["actuators"][0];  // the one with a RUL first
  EXPECT_EQ(a["actuator_id"], "ema_a");
  EXPECT_EQ(a["rul_p05_h"], 41.5);
  EXPECT_EQ(a["rul_p50_h"], 77.25);
  EXPECT_EQ(a["rul_p95_h"], 120.0);
  EXPECT_EQ(a["eol_p50_h"], 30.0 + 77.25);
  EXPECT_DOUBLE_EQ(a["confidence"].get<double>(), 0.9);
  EXPECT_EQ(a["detection_flight_hours"], 20.0);
  EXPECT_EQ(a["state"], "near_end_of_life");  // p05 41.5 <= near_eol_h 50
  EXPECT_EQ(fleet["actuators"][1]["state"], "healthy");
  // The replay brings the history the writers still hold, not only the last sample.
  const auto hist = nlohmann::json::parse(http::get(port, "/api/actuators/ema_a").body);
  EXPECT_EQ(hist["feature"]["rows"].size(), 3u) << hist.dump();
  EXPECT_EQ(hist["anomaly"]["rows"].size(), 3u);
  EXPECT_EQ(hist["rul"]["rows"].size(), 1u);
}

TEST(DashboardBus, ServesTheApiAndDeliversALiveUpdateWithinASecond) {
  TestBus bus;
  BusInputs in(bus.participant());
  const int port = start_dashboard(bus, {{"history_size", 4}});
  ASSERT_GT(port, 0);
  ASSERT_TRUE(in.matched());
  for (uint64_t t = 1; t <= 6; ++t) in.feature.write(s::feature("ema_m", t, 1.0 * t, 0.002 * t));
  in.rul.write(s::rul("ema_m", 6, 6.0, 10.0, 20.0, 30.0));
  // Test commands are volatile: one written before the dashboard's reader has matched the writer back
  // is not delivered, so the test repeats it, as the sequencer does before every test.
  uint64_t command_id = 0;
  poll_json(port, "/api/fleet", [&](const nlohmann::json& j) {
    in.command.write(s::command("aileron_it", "ema_m", "ema_o", ++command_id));
    const auto* r = find_row(j, "ema_m");
    return r && (*r)["rul_valid"] == true && (*r)["last_test_id"] == 6 && (*r)["surface_id"] == "aileron_it";
  });
  const auto hist = nlohmann::json::parse(http::get(port, "/api/actuators/ema_m").body);
  EXPECT_EQ(hist["row"]["surface_id"], "aileron_it");
  EXPECT_EQ(hist["history_size"], 4);
  ASSERT_EQ(hist["feature"]["rows"].size(), 4u);  // 6 published, history_size 4: the newest 4
  EXPECT_EQ(hist["feature"]["rows"][0][0], 3);
  EXPECT_DOUBLE_EQ(hist["feature"]["rows"][3][2].get<double>(), 0.012);
  EXPECT_EQ(hist["feature"]["name"], "fv");
  EXPECT_EQ(hist["feature"]["threshold"], 0.05);
  const auto f1 = nlohmann::json::parse(http::get(port, "/api/actuators/ema_m?feature=f1&points=2").body);
  ASSERT_EQ(f1["feature"]["rows"].size(), 2u);
  EXPECT_DOUBLE_EQ(f1["feature"]["rows"][1][2].get<double>(), 2.0 + 0.006);

  // A live stream: the snapshot first, then the update of a sample published after it.
  http::EventStream es(port, "/events?actuator=ema_m");
  const auto head = es.head();
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_NE(head->headers.at("content-type").find("text/event-stream"), std::string::npos);
  const auto snap = es.next(5s);
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->name, "snapshot");
  const auto sj = nlohmann::json::parse(snap->data);
  EXPECT_EQ(sj["actuator"]["row"]["rul_p50_h"], 20.0);
  EXPECT_EQ(sj["actuator"]["feature"]["rows"].size(), 4u);
  std::vector<double> delays_ms;
  for (uint64_t t = 7; t <= 11; ++t) {
    const auto sent = std::chrono::steady_clock::now();
    in.rul.write(s::rul("ema_m", t, 1.0 * t, 5.0, 12.0 + t, 40.0));
    bool got = false;
    while (!got) {
      const auto e = es.next(2s);
      ASSERT_TRUE(e) << "no live update for test " << t;
      if (e->name != "update") continue;
      const auto u = nlohmann::json::parse(e->data);
      got = u["kind"] == "rul" && u["row"]["actuator_id"] == "ema_m" && u["point"][0] == t;
      if (got) {
        EXPECT_EQ(u["row"]["rul_p50_h"], 12.0 + t);
      }
    }
    delays_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent).count());
  }
  std::sort(delays_ms.begin(), delays_ms.end());
  std::printf("RUL publication -> SSE update, 5 samples: median %.1f ms, max %.1f ms\n", delays_ms[2], delays_ms[4]);
  EXPECT_LT(delays_ms.back(), 1000.0);

  // The dashboard's own heartbeat on the bus counts what it received.
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  const auto beats = collect<phm_ServiceStatus>(
      status, 5s,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j["service"] == "phm-dashboard" && j["received"].get<uint64_t>() >= 12 + command_id) return true;
        }
        return false;
      },
      bus.participant());
  ASSERT_FALSE(beats.empty());

  EXPECT_EQ(bus.children().front().stop(SIGTERM, 5000ms), 0);
}

// Runs promtool check metrics on `text`; its exit code and output.
std::pair<int, std::string> promtool_check(const std::filesystem::path& dir, const std::string& text) {
  const auto file = dir / "metrics.txt";
  std::ofstream(file) << text;
  const std::string cmd = std::string(PHM_PROMTOOL) + " check metrics < " + file.string() + " 2>&1";
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int rc = ::pclose(p);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out};
}

TEST(DashboardBus, MetricsPassPromtoolAndCarryThePublishedPercentilesAndServiceCounters) {
  if (std::string(PHM_PROMTOOL).empty())
    GTEST_SKIP() << "promtool not found (Debian package prometheus; ./phm deps installs it)";
  TestBus bus;
  BusInputs in(bus.participant());
  const int port = start_dashboard(bus);
  ASSERT_GT(port, 0);
  ASSERT_TRUE(in.matched());
  in.rul.write(s::rul("ema_p", 4, 40.0, 11.0, 22.5, 33.0));
  in.anomaly.write(s::anomaly("ema_p", 4, 40.0, 0.75, true, 35.0));
  in.status.write(s::status("phm-prognostics", "it\"host", phm_ACTIVE, 17, 3, 14, "feature \"fv\" not finite"));
  poll_json(port, "/api/fleet", [](const nlohmann::json& j) {
    const auto* r = find_row(j, "ema_p");
    bool svc = false;
    for (const auto& x : j["services"]) svc = svc || x["service"] == "phm-prognostics";
    return r && (*r)["rul_valid"] == true && (*r)["confidence"] == 0.75 && svc;
  });
  http::get(port, "/api/actuators/nobody");  // one 404 in the counters
  // A response is counted once it was sent (cpp-httplib's logger), so a moment after the client has it.
  http::Response m;
  for (int i = 0; i < 40; ++i) {
    m = http::get(port, "/metrics");
    if (m.body.find("phm_dashboard_http_responses_total{code=\"404\"} 1\n") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(m.status, 200);
  EXPECT_NE(m.headers.at("content-type").find("text/plain; version=0.0.4"), std::string::npos);
  const auto [rc, out] = promtool_check(bus.dir(), m.body);
  EXPECT_EQ(rc, 0) << out << "\n" << m.body;
  for (const std::string line : {R"(phm_actuator_rul_seconds{actuator="ema_p",percentile="5"} 39600)",
                                 R"(phm_actuator_rul_seconds{actuator="ema_p",percentile="50"} 81000)",
                                 R"(phm_actuator_rul_seconds{actuator="ema_p",percentile="95"} 118800)",
                                 R"(phm_actuator_end_of_life_operating_seconds{actuator="ema_p"} 225000)",
                                 R"(phm_actuator_anomaly_confidence{actuator="ema_p"} 0.75)",
                                 R"(phm_service_up{service="phm-prognostics",instance="it\"host"} 1)",
                                 R"(phm_service_received_total{service="phm-prognostics",instance="it\"host"} 17)",
                                 R"(phm_service_rejected_total{service="phm-prognostics",instance="it\"host"} 3)",
                                 R"(phm_service_published_total{service="phm-prognostics",instance="it\"host"} 14)",
                                 R"(phm_dashboard_http_responses_total{code="404"} 1)"}) {
    EXPECT_NE(m.body.find(line + "\n"), std::string::npos) << line << "\n" << m.body;
  }
  // promtool itself fails on a broken exposition (the check can fail).
  EXPECT_NE(promtool_check(bus.dir(), "phm_x{a=\"1} 1\n").first, 0);
}

// A free TCP port on 127.0.0.1 (bound and released: another process could take it in between); 0 when
// none could be bound.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  const bool bound = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                     ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  ::close(fd);
  return bound ? ntohs(a.sin_port) : 0;
}

TEST(DashboardBus, APrometheusServerScrapesItOnLoopbackAndAnswersWithThePublishedPercentile) {
  if (std::string(PHM_PROMETHEUS).empty())
    GTEST_SKIP() << "prometheus not found (Debian package prometheus; ./phm deps installs it)";
  TestBus bus;
  BusInputs in(bus.participant());
  const int port = start_dashboard(bus);
  ASSERT_GT(port, 0);
  ASSERT_TRUE(in.matched());
  in.rul.write(s::rul("ema_prom", 9, 90.0, 12.0, 24.0, 48.0));
  poll_json(port, "/api/fleet", [](const nlohmann::json& j) { return find_row(j, "ema_prom") != nullptr; });
  // The scrape configuration of docs/services/dashboard.md, on this dashboard's port.
  const auto config = bus.dir() / "prometheus.yml";
  std::ofstream(config) << "global:\n  scrape_interval: 1s\nscrape_configs:\n  - job_name: phm\n    static_configs:\n"
                        << "      - targets: [\"127.0.0.1:" << port << "\"]\n";
  const int prom_port = free_port();
  ASSERT_GT(prom_port, 0);
  ChildProcess prom("prometheus",
                    {PHM_PROMETHEUS, "--config.file=" + config.string(),
                     "--storage.tsdb.path=" + (bus.dir() / "tsdb").string(),
                     "--web.listen-address=127.0.0.1:" + std::to_string(prom_port), "--log.level=warn"},
                    bus.dir());
  const std::string query =
      "/api/v1/query?query=phm_actuator_rul_seconds%7Bactuator%3D%22ema_prom%22%2Cpercentile%3D%2250%22%7D";
  nlohmann::json answer;
  for (auto deadline = std::chrono::steady_clock::now() + 30s; std::chrono::steady_clock::now() < deadline;) {
    try {
      const http::Response r = http::get(prom_port, query, 2000ms);
      if (r.status == 200) {
        answer = nlohmann::json::parse(r.body);
        if (!answer["data"]["result"].empty()) break;
      }
    } catch (const std::exception&) {  // not listening yet
    }
    ASSERT_TRUE(prom.running()) << prom.log();
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_FALSE(answer["data"]["result"].empty()) << answer.dump() << "\n" << prom.log();
  const auto& r = answer["data"]["result"][0];
  EXPECT_EQ(r["metric"]["job"], "phm");
  EXPECT_EQ(r["value"][1], "86400");  // 24 flight hours as seconds of operation
  EXPECT_EQ(prom.stop(SIGTERM, 10000ms), 0) << prom.log();
}

TEST(DashboardBus, BadRequestsGetAClearErrorAreCountedAndNeverStopIt) {
  TestBus bus;
  BusInputs in(bus.participant());
  const int port = start_dashboard(bus, {{"max_sse_clients", 4}});
  ASSERT_GT(port, 0);
  ASSERT_TRUE(in.matched());
  in.feature.write(s::feature("ema_k", 1, 1.0, 0.01));
  poll_json(port, "/api/fleet", [](const nlohmann::json& j) { return find_row(j, "ema_k") != nullptr; });

  struct Case {
    std::string request;
    int status;
  };
  const std::string big(20000, 'a');
  const std::vector<Case> cases = {
      {http::request("GET", "/api/actuators/nobody"), 404},
      {http::request("GET", "/actuators/nobody"), 404},
      {http::request("GET", "/api/actuators/" + std::string(65, 'x')), 400},
      {http::request("GET", "/api/actuators/ema%01k"), 400},
      {http::request("GET", "/api/actuators/ema%20k"), 400},
      {http::request("GET", "/api/actuators/ema_k?points=abc"), 400},
      {http::request("GET", "/api/actuators/ema_k?points=0"), 400},
      {http::request("GET", "/api/actuators/ema_k?points=99999999999"), 400},
      {http::request("GET", "/api/actuators/ema_k?feature=nope"), 400},
      {http::request("GET", "/api/actuators/ema_k?points=1&points=2"), 400},
      {http::request("GET", "/api/fleet?x=1"), 400},
      {http::request("GET", "/events?actuator=nobody"), 404},
      {http::request("GET", "/nothing/here"), 404},
      {http::request("GET", "/static/../../etc/passwd"), 404},
      {http::request("POST", "/api/fleet", "{}"), 405},
      {http::request("DELETE", "/api/fleet"), 405},
      {http::request("GET", "/api/actuators/" + big), 414},
      {"GET /api/fleet HTTP/1.1\r\nHost: x\r\nX-Big: " + big + "\r\nConnection: close\r\n\r\n", 400},
      {"POST /api/fleet HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\nConnection: close\r\n\r\n" +
           std::string(100000, 'b'),
       405},
  };
  for (const Case& c : cases) {
    const auto r = http::raw(port, c.request);
    ASSERT_TRUE(r) << c.request.substr(0, 80);
    EXPECT_EQ(r->status, c.status) << c.request.substr(0, 80);
    if (c.status != 414 && c.status != 400 && c.status != 413) {
      EXPECT_NE(r->body.find("\"error\""), std::string::npos) << r->body;
    }
  }
  // Not HTTP at all, and a request cut short: closed or a 400, never a crash.
  for (const std::string& junk :
       {std::string("GARBAGE\r\n\r\n"), std::string("\x16\x03\x01\x02\x00", 5), std::string("GET /api/fl")}) {
    http::Connection c(port);
    c.send_all(junk);
    if (junk.rfind("GET", 0) == 0) {
      c.reset();
    } else if (auto r = c.read_response(http::Clock::now() + 3s)) {
      EXPECT_EQ(r->status, 400);
    }
  }
  // Live clients that vanish mid-stream (reset), three rounds of three: their slots are freed within
  // a second or so (each idle stream checks its peer every 0.5 s), or the rounds would exhaust them.
  auto sse_clients_zero = [&] {
    const auto freed = http::Clock::now() + 5s;
    while (http::get(port, "/metrics").body.find("\nphm_dashboard_sse_clients 0\n") == std::string::npos) {
      if (http::Clock::now() > freed) return false;
      std::this_thread::sleep_for(50ms);
    }
    return true;
  };
  for (int round = 0; round < 3; ++round) {
    std::vector<std::unique_ptr<http::EventStream>> streams;
    for (int i = 0; i < 3; ++i) {
      streams.push_back(std::make_unique<http::EventStream>(port, "/events"));
      const auto h = streams.back()->head();
      ASSERT_TRUE(h);
      ASSERT_EQ(h->status, 200) << round << " " << i;
      ASSERT_TRUE(streams.back()->next(3s)) << round << " " << i;
    }
    for (auto& es : streams) es->connection().reset();
    ASSERT_TRUE(sse_clients_zero()) << "vanished live clients still counted, round " << round;
  }
  std::vector<std::unique_ptr<http::EventStream>> open;
  int refused = 0;
  for (int i = 0; i < 6; ++i) {
    open.push_back(std::make_unique<http::EventStream>(port, "/events"));
    const auto h = open.back()->head();
    ASSERT_TRUE(h);
    if (h->status == 503) ++refused;
  }
  EXPECT_EQ(refused, 2);  // max_sse_clients 4
  open.clear();

  // Bad samples on the bus: rejected and counted, the dashboard keeps going.
  in.feature.write(
      s::feature("ema\x01"
                 "bad",
                 1, 1.0, 0.01));
  in.feature.write(s::feature("ema_k", 2, NAN, 0.01));
  in.anomaly.write(s::anomaly("ema_k", 2, 2.0, 7.0, true));
  in.rul.write(s::rul("ema_k", 2, 2.0, 30.0, 20.0, 10.0));
  in.status.write(s::status("phm-x", "i\xff\xfe", phm_ACTIVE, 1, 0, 0, "\xc3("));
  in.feature.write(s::feature("ema_k", 3, 3.0, 0.03));
  in.feature.write(s::feature("ema/s", 1, 1.0, 0.01));  // valid: reached as ema%2Fs
  const auto fleet = poll_json(port, "/api/fleet", [](const nlohmann::json& j) {
    const auto* r = find_row(j, "ema_k");
    return r && (*r)["last_test_id"] == 3 && find_row(j, "ema/s");
  });
  EXPECT_EQ(fleet["actuators"].size(), 2u) << fleet.dump();
  EXPECT_EQ(http::get(port, "/api/actuators/ema%2Fs").status, 200);
  EXPECT_EQ(find_row(fleet, "ema_k")->at("confidence"), nullptr);
  EXPECT_EQ(find_row(fleet, "ema_k")->at("rul_valid"), false);
  dds::Subscription<phm_ServiceStatus> status(bus.participant());
  uint64_t rejected = 0;
  collect<phm_ServiceStatus>(
      status, 5s,
      [&](const std::vector<nlohmann::json>& got) {
        for (const auto& j : got) {
          if (j["service"] == "phm-dashboard") rejected = std::max<uint64_t>(rejected, j["rejected"].get<uint64_t>());
        }
        return rejected >= 4 + cases.size();
      },
      bus.participant());
  EXPECT_GE(rejected, 4 + cases.size());
  const std::string metrics = http::get(port, "/metrics").body;
  EXPECT_NE(metrics.find("phm_dashboard_http_responses_total{code=\"404\"}"), std::string::npos);
  EXPECT_NE(metrics.find("phm_dashboard_sse_clients_refused_total "), std::string::npos);
  EXPECT_EQ(http::get(port, "/api/fleet").status, 200);
  EXPECT_TRUE(bus.children().front().running());
  EXPECT_EQ(bus.children().front().stop(SIGTERM, 5000ms), 0);
}

TEST(DashboardBus, RefusesABadConfigurationWithExitCode78) {
  TestBus bus;
  for (const nlohmann::json& bad :
       {nlohmann::json{{"history_size", 0}}, nlohmann::json{{"http_port", 70000}}, nlohmann::json{{"no_such_key", 1}},
        nlohmann::json{{"chart_js", "/nonexistent/chart.js"}}}) {
    std::ofstream(bus.dir() / "bad.json") << bad.dump();
    ChildProcess& c = bus.start("phm-dashboard", {"--config", (bus.dir() / "bad.json").string(), "--http-port", "0"});
    EXPECT_EQ(c.wait(10000ms), 78) << bad.dump() << "\n" << c.log();
  }
}

}  // namespace
}  // namespace phm::testing
