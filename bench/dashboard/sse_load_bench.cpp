// sse_load_bench.cpp: does load on phm-dashboard's live connections slow its DDS side?
//
// Starts phm-dashboard (loopback DDS, HTTP on 127.0.0.1), publishes RUL estimates on phm_rul at a
// fixed rate and measures, at one measuring Server-Sent-Events client, the delay from each write to
// the arrival of its update event. Two phases with the same publication: alone, and with N more live
// connections open (half of them reading, half never reading) while a churn thread connects and
// resets a connection mid-stream every 50 ms. Reports the delay percentiles and the dashboard's
// resident memory (VmRSS) before, at the end of each phase and after the load is gone.
//
//   bench_dashboard_sse [--clients 100] [--samples 300] [--rate 50] [--domain 168]
#include "http_client.hpp"
#include "phm/common/child_process.hpp"
#include "phm/common/idl_util.hpp"
#include "phm/common/topics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace {

using namespace phm;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

struct Stats {
  std::size_t received = 0;
  double p50 = 0, p95 = 0, p99 = 0, max = 0;
};

// Publishes `n` estimates with test ids from `first` at `rate` per second; the measuring stream
// matches each update to its write time.
Stats run_phase(dds::Publisher<phm_RulEstimate>& pub, testing::http::EventStream& es, uint64_t first, int n,
                double rate) {
  std::map<uint64_t, Clock::time_point> sent;
  std::mutex m;
  std::vector<double> delays_ms;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    while (!done.load() || delays_ms.size() < static_cast<std::size_t>(n)) {
      auto e = es.next(2000ms);
      if (!e) break;
      if (e->name != "update") continue;
      const auto now = Clock::now();
      const auto u = nlohmann::json::parse(e->data);
      if (u.value("kind", "") != "rul") continue;
      const uint64_t t = u["point"][0].get<uint64_t>();
      std::lock_guard lock(m);
      if (auto it = sent.find(t); it != sent.end()) {
        delays_ms.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
      }
    }
  });
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now();
  for (int i = 0; i < n; ++i) {
    phm_RulEstimate s{};
    idl::set_string(s.actuator_id, "ema_bench");
    idl::set_string(s.feature, "fv");
    s.test_id = first + static_cast<uint64_t>(i);
    s.flight_hours = static_cast<double>(s.test_id);
    s.rul_p05_h = 10.0;
    s.rul_p50_h = 20.0;
    s.rul_p95_h = 30.0;
    s.valid = true;
    s.eol_p50_h = s.flight_hours + 20.0;
    s.threshold = 0.05;
    {
      std::lock_guard lock(m);
      sent[s.test_id] = Clock::now();
    }
    pub.write(s);
    next += period;
    std::this_thread::sleep_until(next);
  }
  done = true;
  reader.join();
  Stats st;
  st.received = delays_ms.size();
  if (!delays_ms.empty()) {
    std::sort(delays_ms.begin(), delays_ms.end());
    auto q = [&](double p) {
      return delays_ms[std::min(delays_ms.size() - 1, static_cast<std::size_t>(p * delays_ms.size()))];
    };
    st.p50 = q(0.50);
    st.p95 = q(0.95);
    st.p99 = q(0.99);
    st.max = delays_ms.back();
  }
  return st;
}

}  // namespace

// A measurement tool: an exception out of it ends it through std::terminate, which prints it.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  int clients = 100, samples = 300, domain = 168;
  double rate = 50.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--clients")
      clients = std::stoi(argv[i + 1]);
    else if (k == "--samples")
      samples = std::stoi(argv[i + 1]);
    else if (k == "--rate")
      rate = std::stod(argv[i + 1]);
    else if (k == "--domain")
      domain = std::stoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("phm-bench-dashboard-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string dds_config = std::string("file://") + PHM_DDS_CONFIG;
  const auto port_file = dir / "port";
  const nlohmann::json config = {{"max_sse_clients", clients + 20}};
  std::ofstream(dir / "dashboard.json") << config.dump();
  process::ChildProcess dash("phm-dashboard",
                             {std::string(PHM_BIN_DIR) + "/phm-dashboard", "--domain", std::to_string(domain),
                              "--dds-config", dds_config, "--config", (dir / "dashboard.json").string(), "--http-port",
                              "0", "--port-file", port_file.string(), "--log-level", "warn"},
                             dir);
  int port = 0;
  for (auto deadline = Clock::now() + 15s; port == 0 && Clock::now() < deadline;) {
    std::ifstream in(port_file);
    if (!(in >> port)) std::this_thread::sleep_for(20ms);
  }
  if (port <= 0) {
    std::fprintf(stderr, "phm-dashboard did not listen:\n%s\n", dash.log().c_str());
    return 1;
  }
  dds::Participant participant(static_cast<dds_domainid_t>(domain), dds_config);
  dds::Publisher<phm_RulEstimate> pub(participant);
  for (auto deadline = Clock::now() + 10s; pub.writer().matched_readers() == 0 && Clock::now() < deadline;) {
    std::this_thread::sleep_for(20ms);
  }
  testing::http::EventStream es(port, "/events");
  if (!es.head() || !es.next(5s)) {
    std::fprintf(stderr, "no live stream\n");
    return 1;
  }
  const long rss0 = rss_kib(dash.pid());
  const Stats alone = run_phase(pub, es, 1, samples, rate);
  const long rss_alone = rss_kib(dash.pid());

  // The load: `clients` streams, half read everything, half never read; churn meanwhile.
  std::vector<std::unique_ptr<testing::http::EventStream>> load;
  for (int i = 0; i < clients; ++i) {
    load.push_back(std::make_unique<testing::http::EventStream>(port, "/events"));
    load.back()->head();
  }
  std::atomic<bool> stop{false};
  std::atomic<int> churned{0};
  std::thread readers([&] {
    std::vector<pollfd> fds;
    for (int i = 0; i < clients; i += 2)
      fds.push_back({load[static_cast<std::size_t>(i)]->connection().fd(), POLLIN, 0});
    char buf[65536];
    while (!stop.load()) {
      if (::poll(fds.data(), fds.size(), 100) <= 0) continue;
      for (pollfd& p : fds) {
        if (p.revents & POLLIN) (void)::recv(p.fd, buf, sizeof buf, 0);
      }
    }
  });
  std::thread churn([&] {
    while (!stop.load()) {
      try {
        testing::http::EventStream c(port, "/events");
        c.head(1000ms);
        c.next(200ms);
        c.connection().reset();
        ++churned;
      } catch (const std::exception&) {
      }
      std::this_thread::sleep_for(50ms);
    }
  });
  std::this_thread::sleep_for(1s);
  const Stats loaded = run_phase(pub, es, 1 + static_cast<uint64_t>(samples), samples, rate);
  const long rss_loaded = rss_kib(dash.pid());
  stop = true;
  churn.join();
  readers.join();
  load.clear();
  std::this_thread::sleep_for(2s);
  const long rss_after = rss_kib(dash.pid());
  const std::string metrics = testing::http::get(port, "/metrics").body;
  auto metric = [&](const std::string& name) {
    const auto at = metrics.find("\n" + name + " ");
    return at == std::string::npos
               ? std::string("?")
               : metrics.substr(at + name.size() + 2, metrics.find('\n', at + 1) - at - name.size() - 2);
  };
  std::printf("phm-dashboard under live-connection load: %d RUL samples at %.0f/s per phase\n", samples, rate);
  std::printf("%-44s %8s %8s %8s %8s %8s %10s\n", "phase", "received", "p50 ms", "p95 ms", "p99 ms", "max ms",
              "VmRSS KiB");
  std::printf("%-44s %8zu %8.2f %8.2f %8.2f %8.2f %10ld\n", "1 measuring stream alone", alone.received, alone.p50,
              alone.p95, alone.p99, alone.max, rss_alone);
  const std::string name = "+" + std::to_string(clients) + " streams (half not reading) + churn";
  std::printf("%-44s %8zu %8.2f %8.2f %8.2f %8.2f %10ld\n", name.c_str(), loaded.received, loaded.p50, loaded.p95,
              loaded.p99, loaded.max, rss_loaded);
  std::printf(
      "VmRSS KiB: at start %ld, 2 s after the load closed %ld; churned connections %d; "
      "sse_clients now %s, dropped %s, refused %s\n",
      rss0, rss_after, churned.load(), metric("phm_dashboard_sse_clients").c_str(),
      metric("phm_dashboard_sse_clients_dropped_total").c_str(),
      metric("phm_dashboard_sse_clients_refused_total").c_str());
  const auto rc = dash.stop(SIGTERM, 10000ms);
  std::filesystem::remove_all(dir);
  const bool ok = alone.received == static_cast<std::size_t>(samples) &&
                  loaded.received == static_cast<std::size_t>(samples) && rc == 0;
  if (!ok)
    std::fprintf(stderr, "incomplete: received %zu and %zu of %d, dashboard exit %d\n", alone.received, loaded.received,
                 samples, rc ? *rc : -1);
  return ok ? 0 : 1;
}
