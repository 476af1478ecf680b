// dashboard_node.cpp: see dashboard_node.hpp. The only translation unit that includes httplib.h.
#include "dashboard_node.hpp"

#include "phm/common/idl_util.hpp"
#include "phm/dashboard/web_assets.hpp"

#include <httplib.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

namespace phm::dashboard {

namespace {

using service::ConfigError;

// How often an idle live connection checks that its peer is still there.
constexpr std::chrono::milliseconds kAliveCheck{500};

std::optional<std::size_t> parse_count(const std::string& text, std::size_t max) {
  if (text.empty() || text.size() > 9) return std::nullopt;
  std::size_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::size_t>(c - '0');
  }
  if (v < 1 || v > max) return std::nullopt;
  return v;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void json_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(dump_json({{"error", message}, {"status", status}}), "application/json");
}

}  // namespace

void DashboardOptions::declare(service::Parameters& p) {
  p.add("http_address", http_address, "address to listen on")
      .check(
          [](const std::string& a) -> std::optional<std::string> {
            if (a.empty()) return "must not be empty";
            return std::nullopt;
          },
          "not empty");
  p.add("http_port", http_port, "port to listen on (0: any free one)").range(0, 65535);
  p.add("port_file", port_file, "write the port listened on to this file once listening (\"\": none)");
  p.add("chart_js", chart_js, "Chart.js file served to the pages (Debian's libjs-chart.js)");
  p.add("history_size", model.history_size, "points kept per actuator and series").range(1, 100000);
  p.add("max_actuators", model.max_actuators, "actuators kept; beyond, rejected")
      .range(1, std::numeric_limits<std::size_t>::max());
  p.add("max_services", model.max_services, "service instances kept; the oldest gone one is evicted first")
      .range(1, std::numeric_limits<std::size_t>::max());
  p.add("near_eol_h", model.near_eol_h, "near end of life once a valid RUL's 5 % percentile is below this, h")
      .range(0.0, 1e9);
  p.add("service_stale_s", model.service_stale_s, "a service without a heartbeat for this long is not up, s")
      .check(
          [](const double& v) -> std::optional<std::string> {
            if (!(v > 0.0)) return "must be > 0";
            return std::nullopt;
          },
          "> 0");
  p.add("max_sse_clients", sse.max_clients, "live-update (SSE) clients at most").range(1, 1000);
  p.add("sse_queue_depth", sse.queue_depth, "events queued per live-update client")
      .range(1, std::numeric_limits<std::size_t>::max());
  p.add("sse_keepalive_s", sse_keepalive_s, "keep-alive period of a live-update stream, s").range(0.05, 300.0);
  p.add("replay_depth", replay_depth, "samples per actuator the readers keep (the transient-local replay)")
      .range(1, 100000);
  p.add("http_threads", http_threads, "threads for plain requests, besides one per live connection").range(1, 256);
  p.add("max_body_bytes", max_body_bytes, "largest request body, bytes").range(0, std::size_t{1} << 24);
}

void DashboardOptions::finish(const service::Parameters&, service::CommonOptions&) {}

struct DashboardNode::Impl {
  Impl(service::ServiceRuntime& rt, DashboardOptions o)
      : rt_(rt),
        o_(std::move(o)),
        model_(o_.model),
        hub_(o_.sse),
        features_(rt.participant(), history_qos(o_.replay_depth)),
        anomaly_(rt.participant(), history_qos(o_.replay_depth)),
        rul_(rt.participant(), history_qos(o_.replay_depth)),
        status_(rt.participant(), dds::qos::status_reader()),
        commands_(rt.participant(), command_qos()) {
    chart_js_ = read_file(o_.chart_js);
    if (chart_js_.empty()) {
      throw ConfigError("chart_js '" + o_.chart_js + "' cannot be read (Debian package libjs-chart.js)");
    }
    rt.on_trigger(features_.condition(), [this] { drain(features_); });
    rt.on_trigger(anomaly_.condition(), [this] { drain(anomaly_); });
    rt.on_trigger(rul_.condition(), [this] { drain(rul_); });
    rt.on_trigger(commands_.condition(), [this] { drain(commands_); });
    rt.on_trigger(status_.condition(), [this] { drain_status(); });
    rt.every(std::chrono::milliseconds(250), [this] { sync_counters(); });
    setup_routes();
    port_ = o_.http_port == 0 ? server_.bind_to_any_port(o_.http_address)
                              : (server_.bind_to_port(o_.http_address, o_.http_port) ? o_.http_port : -1);
    if (port_ <= 0) {
      throw std::runtime_error("cannot listen on " + o_.http_address + ":" + std::to_string(o_.http_port));
    }
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    const std::string url = "http://" + o_.http_address + ":" + std::to_string(port_) + "/";
    spdlog::info("serving the fleet dashboard on {}", url);
    std::printf("phm-dashboard: %s\n", url.c_str());
    std::fflush(stdout);
    if (!o_.port_file.empty()) {
      const std::string tmp = o_.port_file + ".tmp";
      { std::ofstream(tmp) << port_ << '\n'; }
      std::rename(tmp.c_str(), o_.port_file.c_str());
    }
  }

  ~Impl() {
    hub_.close();  // the live connections' threads return at once
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }

  static dds::Qos history_qos(int depth) {
    dds::Qos q;
    // KEEP_LAST on the reader: a dashboard never holds a producer back; the transient-local replay
    // gives up to `depth` samples of every actuator at start.
    q.reliable().transient_local().keep_last(depth);
    return q;
  }
  static dds::Qos command_qos() {
    dds::Qos q;
    q.reliable().keep_last(16);
    return q;
  }

  // ---- the DDS side (loop thread) ----------------------------------------------------------------
  template <typename T>
  void drain(dds::Subscription<T>& sub) {
    const auto now = Clock::now();
    std::lock_guard lock(mutex_);
    sub.reader().take_batch([&](const T& s, const dds_sample_info_t&) { handle(model_.apply(s, now)); });
  }

  void drain_status() {
    const auto now = Clock::now();
    std::lock_guard lock(mutex_);
    auto batch = status_.reader().take(64);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const phm_ServiceStatus& s = batch.sample(i);
      if (batch.valid(i)) {
        handle(model_.apply(s, now));
      } else if (batch.info(i).instance_state != DDS_IST_ALIVE) {
        handle(model_.service_gone(idl::get_string(s.service), idl::get_string(s.instance), now), false);
      }
    }
  }

  // Counts and forwards one outcome; called with mutex_ held, so the hub sees updates in model order.
  void handle(const Applied& a, bool count = true) {
    if (count) ++rt_.counters().received;
    if (!a.accepted) {
      if (count && !a.reason.empty()) {
        ++dds_rejected_;
        {
          std::lock_guard lock(rejection_mutex_);
          last_rejection_ = a.reason;
        }
        log_.warn(a.reason.substr(0, 16), "rejected: " + a.reason);
      }
      return;
    }
    if (!a.event.is_null()) hub_.publish(std::make_shared<const std::string>(format_sse("update", dump_json(a.event))));
  }

  void sync_counters() {
    service::Counters& c = rt_.counters();
    c.rejected = dds_rejected_ + http_rejected_.load();
    c.published = hub_.stats().published;
    std::lock_guard lock(rejection_mutex_);
    c.last_rejection = last_rejection_;
  }

  // ---- the HTTP side (server threads) ------------------------------------------------------------
  HttpStats http_stats() const {
    HttpStats h;
    {
      std::lock_guard lock(http_mutex_);
      h.responses_by_status = responses_;
    }
    const EventHub::Stats s = hub_.stats();
    h.sse_clients = s.clients;
    h.sse_clients_dropped = s.dropped;
    h.sse_clients_refused = s.refused;
    h.events_published = s.published;
    return h;
  }

  // Only these query keys are accepted on a route; anything else is a 400.
  static bool only_params(const httplib::Request& req, httplib::Response& res,
                          std::initializer_list<const char*> allowed) {
    for (const auto& [k, v] : req.params) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) {
        json_error(res, 400, "unknown query parameter '" + k.substr(0, 64) + "'");
        return false;
      }
    }
    for (const char* a : allowed) {
      if (req.get_param_value_count(a) > 1) {
        json_error(res, 400, std::string("query parameter '") + a + "' given more than once");
        return false;
      }
    }
    return true;
  }

  // The actuator of a path (percent-decoded: an id with '/' is reached as %2F), checked: 400 for a
  // malformed id, 404 for an unknown one.
  bool known_actuator(const std::string& id, httplib::Response& res) {
    if (!valid_actuator_id(id)) {
      json_error(res, 400, "malformed actuator id");
      return false;
    }
    std::lock_guard lock(mutex_);
    if (!model_.find(id)) {
      json_error(res, 404, "unknown actuator '" + id + "'");
      return false;
    }
    return true;
  }

  void serve_asset(httplib::Response& res, const char* name) {
    const WebAsset* a = find_web_asset(name);
    if (!a) return json_error(res, 404, "not found");
    res.set_header("Cache-Control", "no-cache");
    res.set_content(a->body.data(), a->body.size(), std::string(a->content_type).c_str());
  }

  void setup_routes() {
    using httplib::Request;
    using httplib::Response;
    const std::size_t threads = o_.sse.max_clients + o_.http_threads;
    server_.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    server_.set_payload_max_length(o_.max_body_bytes);
    server_.set_keep_alive_timeout(2);
    server_.set_read_timeout(5, 0);
    server_.set_write_timeout(5, 0);
    server_.set_pre_routing_handler([](const Request& req, Response& res) {
      if (req.method != "GET" && req.method != "HEAD") {
        res.set_header("Allow", "GET, HEAD");
        json_error(res, 405, "method not allowed");
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    server_.set_error_handler([](const Request&, Response& res) {
      if (res.body.empty()) json_error(res, res.status, "HTTP " + std::to_string(res.status));
    });
    server_.set_exception_handler(
        [](const Request&, Response& res, std::exception_ptr) { json_error(res, 500, "internal error"); });
    server_.set_logger([this](const Request& req, const Response& res) { count_response(req, res); });

    server_.Get("/", [this](const Request& req, Response& res) {
      if (only_params(req, res, {})) serve_asset(res, "fleet.html");
    });
    server_.Get(R"(/actuators/(.+))", [this](const Request& req, Response& res) {
      if (only_params(req, res, {}) && known_actuator(req.matches[1], res)) serve_asset(res, "actuator.html");
    });
    server_.Get(R"(/static/(dashboard\.js|dashboard\.css))",
                [this](const Request& req, Response& res) { serve_asset(res, std::string(req.matches[1]).c_str()); });
    // Browsers ask for it on every page: no icon, and no 404 counted as a rejection.
    server_.Get("/favicon.ico", [](const Request&, Response& res) { res.status = 204; });
    server_.Get("/static/chart.js", [this](const Request&, Response& res) {
      res.set_header("Cache-Control", "max-age=3600");
      res.set_content(chart_js_, "text/javascript; charset=utf-8");
    });
    server_.Get("/api/fleet", [this](const Request& req, Response& res) {
      if (!only_params(req, res, {})) return;
      std::string body;
      {
        std::lock_guard lock(mutex_);
        body = dump_json(model_.fleet_json(Clock::now()));
      }
      res.set_header("Cache-Control", "no-store");
      res.set_content(body, "application/json");
    });
    server_.Get(R"(/api/actuators/(.+))", [this](const Request& req, Response& res) {
      if (!only_params(req, res, {"feature", "points"})) return;
      std::string feature;
      if (req.has_param("feature")) {
        feature = req.get_param_value("feature");
        const auto& names = feature_names();
        if (std::find(names.begin(), names.end(), feature) == names.end())
          return json_error(res, 400, "unknown feature");
      }
      std::size_t points = SIZE_MAX;
      if (req.has_param("points")) {
        auto p = parse_count(req.get_param_value("points"), 100000);
        if (!p) return json_error(res, 400, "points must be an integer in [1, 100000]");
        points = *p;
      }
      const std::string id = req.matches[1];
      if (!valid_actuator_id(id)) return json_error(res, 400, "malformed actuator id");
      std::optional<nlohmann::json> j;
      {
        std::lock_guard lock(mutex_);
        j = model_.actuator_json(id, Clock::now(), feature, points);
      }
      if (!j) return json_error(res, 404, "unknown actuator '" + id + "'");
      res.set_header("Cache-Control", "no-store");
      res.set_content(dump_json(*j), "application/json");
    });
    server_.Get("/metrics", [this](const Request& req, Response& res) {
      if (!only_params(req, res, {})) return;
      const HttpStats h = http_stats();
      std::string body;
      {
        std::lock_guard lock(mutex_);
        body = model_.metrics_text(Clock::now(), h);
      }
      res.set_content(body, "text/plain; version=0.0.4; charset=utf-8");
    });
    server_.Get("/events", [this](const Request& req, Response& res) { serve_events(req, res); });
  }

  void serve_events(const httplib::Request& req, httplib::Response& res) {
    if (!only_params(req, res, {"actuator"})) return;
    std::string actuator;
    if (req.has_param("actuator")) {
      actuator = req.get_param_value("actuator");
      if (!known_actuator(actuator, res)) return;
    }
    std::shared_ptr<EventHub::Client> client;
    {
      // The snapshot and the subscription under the model's lock: no update is missed or repeated.
      std::lock_guard lock(mutex_);
      const auto now = Clock::now();
      nlohmann::json snap = {{"fleet", model_.fleet_json(now)}, {"service_stale_s", o_.model.service_stale_s}};
      if (!actuator.empty()) snap["actuator"] = model_.actuator_json(actuator, now).value_or(nlohmann::json(nullptr));
      client = hub_.subscribe(
          std::make_shared<const std::string>("retry: 1000\n" + format_sse("snapshot", dump_json(snap))));
    }
    if (!client) {
      res.set_header("Retry-After", "5");
      return json_error(res, 503, "too many live connections");
    }
    res.set_header("Cache-Control", "no-store");
    const auto keepalive = std::chrono::milliseconds(static_cast<int64_t>(o_.sse_keepalive_s * 1000));
    auto last_write = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, client, keepalive, last_write](std::size_t, httplib::DataSink& sink) {
          // Waits at most kAliveCheck at a time, so that a peer that vanished is noticed (and its
          // slot freed) within about that long even when nothing is published.
          auto events = hub_.next(client, std::min(keepalive, kAliveCheck));
          if (!events) return false;  // closed: overflow or shutdown
          if (events->empty()) {
            if (!sink.is_writable()) return false;
            if (std::chrono::steady_clock::now() - *last_write < keepalive) return true;
            static constexpr char kKeepAlive[] = ": keep-alive\n\n";
            *last_write = std::chrono::steady_clock::now();
            return sink.write(kKeepAlive, sizeof kKeepAlive - 1);
          }
          for (const EventHub::Event& e : *events) {
            if (!sink.write(e->data(), e->size())) return false;
          }
          *last_write = std::chrono::steady_clock::now();
          return true;
        },
        [this, client](bool) { hub_.unsubscribe(client); });
  }

  void count_response(const httplib::Request& req, const httplib::Response& res) {
    std::lock_guard lock(http_mutex_);
    ++responses_[res.status];
    if (res.status >= 400 && res.status < 500) {
      http_rejected_.fetch_add(1);
      std::string what = "HTTP " + std::to_string(res.status) + " " + req.method.substr(0, 8) + " " +
                         req.path.substr(0, 120);
      for (char& ch : what) {
        if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e) ch = '?';
      }
      std::lock_guard rlock(rejection_mutex_);
      last_rejection_ = what;
    }
  }

  service::ServiceRuntime& rt_;
  DashboardOptions o_;
  std::mutex mutex_;  // guards model_ (loop thread and server threads)
  FleetModel model_;
  EventHub hub_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Subscription<phm_AnomalyStatus> anomaly_;
  dds::Subscription<phm_RulEstimate> rul_;
  dds::Subscription<phm_ServiceStatus> status_;
  dds::Subscription<phm_TestCommand> commands_;
  std::string chart_js_;
  service::RateLimitedLog log_;
  uint64_t dds_rejected_ = 0;  // loop thread only
  std::atomic<uint64_t> http_rejected_{0};
  std::mutex rejection_mutex_;  // guards last_rejection_: the latest, from DDS or HTTP
  std::string last_rejection_;
  mutable std::mutex http_mutex_;  // guards responses_
  std::map<int, uint64_t> responses_;
  httplib::Server server_;
  std::thread thread_;
  int port_ = -1;
};

DashboardNode::DashboardNode(service::ServiceRuntime& rt, DashboardOptions options)
    : impl_(std::make_unique<Impl>(rt, std::move(options))) {}

DashboardNode::~DashboardNode() = default;

int DashboardNode::port() const { return impl_->port_; }

}  // namespace phm::dashboard
