// phm-inject: bad input on every input topic of phm-feature, phm-anomaly and phm-prognostics (issue 9).
//
//   phm-inject [--domain N] [--dds-config URI] [--classes all|nan_inf,flood,...] [--actuators 4]
//              [--flood-s 10] [--oversize 2000000] [--settle] [--json report.json] [--seed 1]
//
// The input topics are phm_phase_currents (read by phm-feature), phm_feature (phm-anomaly and
// phm-prognostics) and phm_anomaly (phm-prognostics); see docs/topics.md. For each class of
// malformed sample, in a fixed order, it publishes on every topic where the class applies, then
// (with --settle) waits until the services' heartbeats on phm_service_status have stopped changing,
// and records by how much each service's received, rejected and published counters moved. Classes:
//
//   nan_inf               NaN and infinities in samples, sample rate, flight hours, feature, confidence
//   empty_sequences       windows with empty current sequences
//   mismatched_sequences  windows whose phase, voltage or theoretical-current sequences differ in length
//   oversized_sequences   windows with --oversize samples per sequence (the IDL sequences are unbounded)
//   long_strings          ids and strings of 100 kB and 1 MB, sent with a wide type (wide.idl)
//   unknown_actuators     ids not configured, empty ids, ids with control characters or spaces
//   repeated_test_ids     a good sample, then the same test id three times
//   out_of_order_test_ids a good sample, then lower, never-seen test ids
//   time_backwards        a higher test id with fewer flight hours (and negative hours)
//   flood                 good samples on all three topics at once, as fast as the writers go, --flood-s
//   good_after            good samples the services must still process: a window, a feature, a detection
//
// Valid samples use the actuators inj_w0.. (windows) and inj_f0.. (features and detections), so the
// services' allowed_actuators lists can name them; unknown ones are inj_unknown_*. Every run with the
// same seed sends the same samples. Exit: 0 sent (and settled), 1 a runtime failure or a class that did
// not settle, 78 bad usage.
#include "phm/common/idl_util.hpp"
#include "phm/common/service.hpp"
#include "wide.h"

#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <thread>

namespace {

using namespace phm;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr const char* kWindows = "phm_phase_currents";
constexpr const char* kFeatures = "phm_feature";
constexpr const char* kAnomaly = "phm_anomaly";
const std::vector<std::string> kServices{"phm-feature", "phm-anomaly", "phm-prognostics"};

const std::vector<std::string> kAllClasses{
    "nan_inf",           "empty_sequences",   "mismatched_sequences",  "oversized_sequences", "long_strings",
    "unknown_actuators", "repeated_test_ids", "out_of_order_test_ids", "time_backwards",      "flood",
    "good_after"};

struct Options {
  service::CommonOptions common;
  std::string classes = "all";
  int actuators = 4;
  double flood_s = 10.0;
  std::string flood_topics = "phm_phase_currents,phm_feature,phm_anomaly";
  std::size_t oversize = 2'000'000;
  std::size_t window_samples = 5000;  // per channel: 0.5 s at 10 kHz, the size of a real window (§4)
  bool settle = false;
  double settle_quiet_s = 0.6;
  double settle_timeout_s = 60.0;
  double match_timeout_s = 20.0;
  std::string json_file;
  uint64_t seed = 1;
  uint64_t first_test_id = 1;  // a second run against the same services starts above the first
};

// What was sent on one topic in one class.
struct Sent {
  uint64_t bad = 0;                // malformed samples written
  uint64_t good = 0;               // valid samples written (the class needs them, or the flood)
  uint64_t transport_dropped = 0;  // of the bad ones: a reader's type bound discards them before the service
  uint64_t write_timeouts = 0;     // writes that blocked longer than the reliability max_blocking_time
};

struct Counts {
  uint64_t received = 0, rejected = 0, published = 0;
  std::string last_rejection;
  uint32_t pid = 0;
  int state = -1;
};

struct ClassReport {
  std::string name;
  std::map<std::string, Sent> topics;
  std::map<std::string, Counts> delta;  // per service, over the class
  std::map<std::string, std::string> last_rejection;
  bool settled = true;
  double seconds = 0.0;
  std::string note;
};

// ---------------------------------------------------------------------------------------------
// Sample builders.

struct Window {
  std::string actuator;
  std::string surface = "inj_surface";
  uint64_t test_id = 0;
  double flight_hours = 0.0;
  double sample_rate_hz = 10000.0;
  phm_ActuatorRole role = phm_ROLE_MONITORED;
  std::vector<float> ch[9];  // i_a i_b i_c v_a v_b v_c ihat_a ihat_b ihat_c

  phm_PhaseCurrentWindow sample() const {
    phm_PhaseCurrentWindow s{};
    idl::set_string(s.actuator_id, actuator);
    idl::set_string(s.surface_id, surface);
    s.test_id = test_id;
    s.flight_hours = flight_hours;
    s.sample_rate_hz = sample_rate_hz;
    s.role = role;
    const auto seqs = idl::window_sequences(s);
    for (int k = 0; k < 9; ++k) idl::borrow_sequence(*seqs[k], ch[k]);
    return s;
  }
};

// A balanced three-phase window at 200 Hz with a small imbalance on phase a, voltages and theoretical
// currents of the same length: what phm-feature accepts.
Window valid_window(const std::string& actuator, uint64_t test_id, double flight_hours, std::size_t n,
                    std::mt19937_64& rng) {
  Window w;
  w.actuator = actuator;
  w.test_id = test_id;
  w.flight_hours = flight_hours;
  std::normal_distribution<double> noise(0.0, 0.02);
  const double imbalance = 1.02 + 0.002 * noise(rng);
  for (std::size_t p = 0; p < 3; ++p) {
    const double phase = -2.0 * std::numbers::pi * static_cast<double>(p) / 3.0;
    const double amp = p == 0 ? 8.0 * imbalance : 8.0;
    w.ch[p].resize(n);
    w.ch[3 + p].resize(n);
    w.ch[6 + p].resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / w.sample_rate_hz;
      const double arg = 2.0 * std::numbers::pi * 200.0 * t + phase;
      w.ch[p][k] = static_cast<float>(amp * std::cos(arg) + noise(rng));
      w.ch[3 + p][k] = static_cast<float>(40.0 * std::cos(arg + 0.3));
      w.ch[6 + p][k] = static_cast<float>(8.0 * std::cos(arg));
    }
  }
  return w;
}

phm_FeatureSample feature_sample(const std::string& actuator, uint64_t test_id, double flight_hours, double fv) {
  phm_FeatureSample s{};
  idl::set_string(s.actuator_id, actuator);
  s.test_id = test_id;
  s.flight_hours = flight_hours;
  s.f1 = 8.1;
  s.f2 = 0.11;
  s.f3 = 0.15;
  s.fv = fv;
  s.i_neg_a = 0.08;
  s.i_pos_a = 8.0;
  s.neg_seq_ratio = 0.01;
  s.z_neg_ohm = 3.0;
  return s;
}

phm_AnomalyStatus anomaly_sample(const std::string& actuator, uint64_t test_id, double flight_hours, bool detected) {
  phm_AnomalyStatus s{};
  idl::set_string(s.actuator_id, actuator);
  s.test_id = test_id;
  s.flight_hours = flight_hours;
  s.confidence = detected ? 0.97 : 0.05;
  s.detected = detected;
  s.detection_flight_hours = detected ? flight_hours : idl::kNaN;
  idl::set_string(s.detector, "data");
  idl::set_string(s.feature, "fv");
  return s;
}

// The next valid (test id, flight hours) of one actuator on one topic.
struct Cursor {
  uint64_t test_id = 1;
  double flight_hours = 10.0;
  std::pair<uint64_t, double> next() {
    auto r = std::make_pair(test_id, flight_hours);
    ++test_id;
    flight_hours += 1.5;
    return r;
  }
};

// The wide types of wide.idl, published under phm.idl's type names without XTypes metadata (see wide.idl).
dds_topic_descriptor_t renamed(const dds_topic_descriptor_t& d, const char* type_name) {
  return dds_topic_descriptor_t{d.m_size,
                                d.m_align,
                                d.m_flagset & ~static_cast<uint32_t>(DDS_TOPIC_XTYPES_METADATA),
                                d.m_nkeys,
                                type_name,
                                d.m_keys,
                                d.m_nops,
                                d.m_ops,
                                d.m_meta,
                                dds_type_meta_ser{nullptr, 0},
                                dds_type_meta_ser{nullptr, 0},
                                d.restrict_data_representation};
}

class WideWriter {
 public:
  WideWriter(const dds::Participant& p, const dds_topic_descriptor_t& desc, const char* topic, const dds::Qos& qos)
      : desc_(desc) {
    topic_ = dds::Entity(
        dds::check(dds_create_topic(p.handle(), &desc_, topic, qos.get(), nullptr), "dds_create_topic (wide)"));
    writer_ = dds::Entity(
        dds::check(dds_create_writer(p.handle(), topic_.handle(), qos.get(), nullptr), "dds_create_writer (wide)"));
  }
  void write(const void* sample) { dds::check(dds_write(writer_.handle(), sample), "dds_write (wide)"); }
  uint32_t matched() const {
    dds_publication_matched_status_t st{};
    dds::check(dds_get_publication_matched_status(writer_.handle(), &st), "matched (wide)");
    return st.current_count;
  }

 private:
  dds_topic_descriptor_t desc_;
  dds::Entity topic_;
  dds::Entity writer_;
};

// ---------------------------------------------------------------------------------------------

class Injector {
 public:
  Injector(const Options& o, service::ServiceRuntime& rt)
      : o_(o),
        rt_(rt),
        rng_(o.seed),
        windows_(rt.participant()),
        features_(rt.participant()),
        anomaly_(rt.participant()),
        status_(rt.participant(), dds::qos::status_reader()) {
    for (int k = 0; k < o.actuators; ++k) {
      w_actuators_.push_back("inj_w" + std::to_string(k));
      f_actuators_.push_back("inj_f" + std::to_string(k));
      for (Cursor* c : {&wcur_[w_actuators_.back()], &fcur_[f_actuators_.back()]}) {
        c->test_id = o.first_test_id;
        c->flight_hours = 10.0 + 1.5 * static_cast<double>(o.first_test_id - 1);
      }
    }
  }

  int run(const std::vector<std::string>& classes) {
    if (!wait_for_readers()) return service::kExitFailure;
    if (o_.settle && !settle(nullptr, nullptr)) {
      spdlog::error("the services did not reach a steady state before the first class");
      return service::kExitFailure;
    }
    bool all_settled = true;
    for (const std::string& c : classes) {
      ClassReport r;
      r.name = c;
      const auto before = totals();
      const auto t0 = Clock::now();
      send(c, r);
      if (o_.settle) r.settled = settle(&r, &before);
      r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      const auto after = totals();
      for (const std::string& s : kServices) {
        Counts d;
        d.received = after.at(s).received - before.at(s).received;
        d.rejected = after.at(s).rejected - before.at(s).rejected;
        d.published = after.at(s).published - before.at(s).published;
        d.last_rejection = after.at(s).last_rejection;
        d.pid = after.at(s).pid;
        d.state = after.at(s).state;
        r.delta[s] = d;
      }
      all_settled = all_settled && r.settled;
      print(r);
      reports_.push_back(std::move(r));
    }
    if (!o_.json_file.empty()) write_json();
    return all_settled ? service::kExitOk : service::kExitFailure;
  }

 private:
  // ----- bus bookkeeping

  bool wait_for_readers() {
    const auto deadline = Clock::now() + std::chrono::duration<double>(o_.match_timeout_s);
    while (Clock::now() < deadline && !rt_.stopping()) {
      if (windows_.writer().matched_readers() >= 1 && features_.writer().matched_readers() >= 1 &&
          anomaly_.writer().matched_readers() >= 1) {
        return true;
      }
      std::this_thread::sleep_for(20ms);
    }
    spdlog::error("no reader matched on one of the input topics within {} s (windows {}, features {}, anomaly {})",
                  o_.match_timeout_s, windows_.writer().matched_readers(), features_.writer().matched_readers(),
                  anomaly_.writer().matched_readers());
    return false;
  }

  void poll_status() {
    status_.reader().take_each([this](const phm_ServiceStatus& s, const dds_sample_info_t&) {
      Counts c;
      c.received = s.received;
      c.rejected = s.rejected;
      c.published = s.published;
      c.last_rejection = idl::get_string(s.last_rejection);
      c.pid = s.pid;
      c.state = static_cast<int>(s.state);
      latest_[{idl::get_string(s.service), idl::get_string(s.instance)}] = c;
    });
  }

  // Sums over the instances of each service.
  std::map<std::string, Counts> totals() {
    poll_status();
    std::map<std::string, Counts> out;
    for (const std::string& s : kServices) out[s] = Counts{};
    for (const auto& [key, c] : latest_) {
      auto it = out.find(key.first);
      if (it == out.end()) continue;
      it->second.received += c.received;
      it->second.rejected += c.rejected;
      it->second.published += c.published;
      it->second.last_rejection = c.last_rejection;
      it->second.pid = c.pid;
      it->second.state = c.state;
    }
    return out;
  }

  // Every sample that reached a service's reader is counted as received, whatever becomes of it; a
  // service's outputs are inputs of the next (phm-feature -> phm-anomaly, phm-prognostics; phm-anomaly
  // -> phm-prognostics). True when every service has received all of it.
  static bool all_received(const ClassReport& r, const std::map<std::string, Counts>& before,
                           const std::map<std::string, Counts>& now) {
    auto reached = [&](const char* topic) {
      const auto it = r.topics.find(topic);
      return it == r.topics.end() ? 0 : it->second.bad + it->second.good - it->second.transport_dropped;
    };
    auto d = [&](const std::string& svc, uint64_t Counts::*field) {
      return now.at(svc).*field - before.at(svc).*field;
    };
    const uint64_t feature_in = reached(kWindows);
    const uint64_t anomaly_in = reached(kFeatures) + d("phm-feature", &Counts::published);
    const uint64_t prognostics_in = anomaly_in + reached(kAnomaly) + d("phm-anomaly", &Counts::published);
    return d("phm-feature", &Counts::received) >= feature_in && d("phm-anomaly", &Counts::received) >= anomaly_in &&
           d("phm-prognostics", &Counts::received) >= prognostics_in;
  }

  // Waits until every service has received what the class sent (all_received) and the counters of
  // every service have not moved for settle_quiet_s (a heartbeat arrives every --heartbeat seconds, so
  // the quiet time must span several).
  bool settle(ClassReport* r, const std::map<std::string, Counts>* before) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(o_.settle_timeout_s);
    auto snapshot = totals();
    auto quiet_since = Clock::now();
    while (Clock::now() < deadline && !rt_.stopping()) {
      std::this_thread::sleep_for(50ms);
      auto now_counts = totals();
      bool same = true;
      for (const std::string& s : kServices) {
        const Counts& a = snapshot.at(s);
        const Counts& b = now_counts.at(s);
        if (a.received != b.received || a.rejected != b.rejected || a.published != b.published) same = false;
      }
      bool all_seen = true;
      for (const std::string& s : kServices) all_seen = all_seen && now_counts.at(s).state >= 0;
      if (r && before && !all_received(*r, *before, now_counts)) all_seen = false;
      if (!same) {
        snapshot = now_counts;
        quiet_since = Clock::now();
      } else if (all_seen && Clock::now() - quiet_since >= std::chrono::duration<double>(o_.settle_quiet_s)) {
        return true;
      }
    }
    if (r) r->note += "did not settle within " + std::to_string(o_.settle_timeout_s) + " s; ";
    return false;
  }

  // ----- writing, counted

  // A write the transport holds back past the writer's max_blocking_time (2 s) times out. Outside the
  // flood the injector insists, as a persistent writer would, for up to 60 s (a 24 MB window on a
  // loaded machine takes more than 2 s to be acknowledged); in the flood a time-out is counted and the
  // sample dropped: that is the transport pushing back.
  template <typename F>
  bool write_retrying(F&& write) {
    const auto give_up = Clock::now() + (flooding_ ? 0s : 60s);
    for (;;) {
      try {
        write();
        return true;
      } catch (const dds::DdsError& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT || Clock::now() >= give_up || rt_.stopping()) return false;
      }
    }
  }

  void put_window(const Window& w, Sent& sent, bool bad) {
    if (write_retrying([&] { windows_.write(w.sample()); })) {
      ++(bad ? sent.bad : sent.good);
    } else {
      ++sent.write_timeouts;
    }
  }
  void put_feature(const phm_FeatureSample& f, Sent& sent, bool bad) {
    if (write_retrying([&] { features_.write(f); })) {
      ++(bad ? sent.bad : sent.good);
    } else {
      ++sent.write_timeouts;
    }
  }
  void put_anomaly(const phm_AnomalyStatus& a, Sent& sent, bool bad) {
    if (write_retrying([&] { anomaly_.write(a); })) {
      ++(bad ? sent.bad : sent.good);
    } else {
      ++sent.write_timeouts;
    }
  }

  Window next_valid_window(const std::string& actuator, std::size_t n = 0) {
    auto [id, h] = wcur_[actuator].next();
    return valid_window(actuator, id, h, n ? n : o_.window_samples, rng_);
  }
  // A fresh id for a malformed sample: the next one the actuator would use, not consumed, so that a
  // wrongly accepted malformed sample makes the following good sample a repeat and the counts differ.
  Window malformed_base(const std::string& actuator, std::size_t n = 0) {
    const Cursor c = wcur_[actuator];
    return valid_window(actuator, c.test_id, c.flight_hours, n ? n : o_.window_samples, rng_);
  }
  double healthy_fv() {
    std::normal_distribution<double> d(0.0120, 0.0004);
    return d(rng_);
  }

  void send(const std::string& c, ClassReport& r) {
    Sent& W = r.topics[kWindows];
    Sent& F = r.topics[kFeatures];
    Sent& A = r.topics[kAnomaly];
    const std::string wa = w_actuators_[0], wb = w_actuators_[1 % w_actuators_.size()];
    const std::string fa = f_actuators_[0], fb = f_actuators_[1 % f_actuators_.size()];
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const double dnan = std::numeric_limits<double>::quiet_NaN();
    const double dinf = std::numeric_limits<double>::infinity();
    // A malformed feature or status carries the actuator's next id, not consumed (see malformed_base).
    auto fnext = [&](const std::string& a) { return fcur_[a]; };

    if (c == "nan_inf") {
      {
        Window w = malformed_base(wa);
        w.ch[0][17] = nan;
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);
        w.ch[4][3] = inf;
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);
        w.ch[8][w.ch[8].size() - 1] = -inf;
        put_window(w, W, true);
      }
      for (double rate : {dnan, dinf}) {
        Window w = malformed_base(wa);
        w.sample_rate_hz = rate;
        put_window(w, W, true);
      }
      for (double h : {dnan, -dinf}) {
        Window w = malformed_base(wa);
        w.flight_hours = h;
        put_window(w, W, true);
      }
      const Cursor k = fnext(fa);
      for (double fv : {dnan, dinf, -dinf}) put_feature(feature_sample(fa, k.test_id, k.flight_hours, fv), F, true);
      for (double h : {dnan, dinf}) put_feature(feature_sample(fa, k.test_id, h, healthy_fv()), F, true);
      {
        phm_AnomalyStatus a = anomaly_sample(fa, k.test_id, k.flight_hours, true);
        a.confidence = dnan;
        put_anomaly(a, A, true);
        a = anomaly_sample(fa, k.test_id, k.flight_hours, true);
        a.detection_flight_hours = dnan;
        put_anomaly(a, A, true);
        a = anomaly_sample(fa, k.test_id, dinf, true);
        put_anomaly(a, A, true);
        a = anomaly_sample(fa, k.test_id, k.flight_hours, false);
        a.confidence = -dinf;
        put_anomaly(a, A, true);
      }
    } else if (c == "empty_sequences") {
      {
        Window w = malformed_base(wa);
        for (auto& ch : w.ch) ch.clear();
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);  // currents empty, voltages and î present
        for (int p = 0; p < 3; ++p) w.ch[p].clear();
        put_window(w, W, true);
      }
      r.note += "phm_feature and phm_anomaly carry no sequence; ";
    } else if (c == "mismatched_sequences") {
      {
        Window w = malformed_base(wa);
        w.ch[1].pop_back();
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);
        w.ch[2].clear();
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);
        w.ch[5].pop_back();
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);  // only ihat_a present
        w.ch[7].clear();
        w.ch[8].clear();
        put_window(w, W, true);
      }
      r.note += "phm_feature and phm_anomaly carry no sequence; ";
    } else if (c == "oversized_sequences") {
      {
        Window w = malformed_base(wa, 16);
        for (int p = 0; p < 9; ++p) w.ch[p].clear();
        for (int p = 0; p < 3; ++p) w.ch[p].assign(o_.oversize, 1.0f);
        put_window(w, W, true);
      }
      {
        Window w = malformed_base(wa);  // a valid window with one oversized voltage
        w.ch[3].assign(o_.oversize, 1.0f);
        put_window(w, W, true);
      }
      r.note += "oversize " + std::to_string(o_.oversize) + " samples per sequence; ";
    } else if (c == "long_strings") {
      send_long_strings(r);
    } else if (c == "unknown_actuators") {
      std::vector<std::string> ids;
      for (int k = 0; k < 5; ++k) ids.push_back("inj_unknown_" + std::to_string(k));
      ids.push_back("");
      ids.push_back("inj w0");          // a space
      ids.push_back("inj_w0\x01\x7f");  // control characters
      for (const std::string& id : ids) {
        Window w = valid_window(id, 1, 10.0, o_.window_samples, rng_);
        put_window(w, W, true);
        put_feature(feature_sample(id, 1, 10.0, healthy_fv()), F, true);
        put_anomaly(anomaly_sample(id, 1, 10.0, true), A, true);
      }
    } else if (c == "repeated_test_ids") {
      {
        const Window w = next_valid_window(wa);
        put_window(w, W, false);
        for (int k = 0; k < 3; ++k) put_window(w, W, true);
      }
      {
        auto [id, h] = fcur_[fa].next();
        const phm_FeatureSample f = feature_sample(fa, id, h, healthy_fv());
        put_feature(f, F, false);
        for (int k = 0; k < 3; ++k) put_feature(f, F, true);
        // Repeated non-detections: harmless to a consumer of the first detection only.
        for (int k = 0; k < 3; ++k) put_anomaly(anomaly_sample(fa, id, h, false), A, true);
      }
    } else if (c == "out_of_order_test_ids") {
      {
        const Cursor c0 = wcur_[wa];
        wcur_[wa].next();
        wcur_[wa].next();
        const Window w = next_valid_window(wa);  // skips two ids
        put_window(w, W, false);
        put_window(valid_window(wa, c0.test_id + 1, c0.flight_hours + 1.5, o_.window_samples, rng_), W, true);
        put_window(valid_window(wa, c0.test_id, c0.flight_hours, o_.window_samples, rng_), W, true);
      }
      {
        const Cursor c0 = fcur_[fa];
        fcur_[fa].next();
        fcur_[fa].next();
        auto [id, h] = fcur_[fa].next();
        put_feature(feature_sample(fa, id, h, healthy_fv()), F, false);
        put_feature(feature_sample(fa, c0.test_id + 1, c0.flight_hours + 1.5, healthy_fv()), F, true);
        put_feature(feature_sample(fa, c0.test_id, c0.flight_hours, healthy_fv()), F, true);
        put_anomaly(anomaly_sample(fa, c0.test_id, c0.flight_hours, false), A, true);
      }
    } else if (c == "time_backwards") {
      {
        const Window w = next_valid_window(wb);
        put_window(w, W, false);
        auto [id, h] = wcur_[wb].next();  // the id is consumed: phm-feature keeps no clock (docs/reliability.md)
        (void)h;
        put_window(valid_window(wb, id, w.flight_hours - 1.0, o_.window_samples, rng_), W, true);
      }
      {
        auto [id, h] = fcur_[fb].next();
        put_feature(feature_sample(fb, id, h, healthy_fv()), F, false);
        const Cursor k = fcur_[fb];
        put_feature(feature_sample(fb, k.test_id, h - 1.0, healthy_fv()), F, true);
        put_feature(feature_sample(fb, k.test_id + 1, -1.0, healthy_fv()), F, true);
        put_anomaly(anomaly_sample(fb, k.test_id, h - 1.0, false), A, true);
      }
    } else if (c == "flood") {
      flood(W, F, A);
    } else if (c == "good_after") {
      put_window(next_valid_window(wa), W, false);
      auto [id, h] = fcur_[fa].next();
      put_feature(feature_sample(fa, id, h, healthy_fv()), F, false);
      // A detection at that feature starts the prognosis (one estimate); one more feature, one more.
      put_anomaly(anomaly_sample(fa, id, h, true), A, false);
      std::this_thread::sleep_for(200ms);
      auto [id2, h2] = fcur_[fa].next();
      put_feature(feature_sample(fa, id2, h2, healthy_fv()), F, false);
    }
  }

  void send_long_strings(ClassReport& r) {
    Sent& W = r.topics[kWindows];
    Sent& F = r.topics[kFeatures];
    Sent& A = r.topics[kAnomaly];
    // A second participant: the wide types carry phm.idl's type names, which this process's first
    // participant has already bound to the real types.
    dds::Participant p(o_.common.domain, o_.common.dds_config);
    const dds_topic_descriptor_t wd = renamed(phm_wide_PhaseCurrentWindow_desc, "phm::PhaseCurrentWindow");
    const dds_topic_descriptor_t fd = renamed(phm_wide_FeatureSample_desc, "phm::FeatureSample");
    const dds_topic_descriptor_t ad = renamed(phm_wide_AnomalyStatus_desc, "phm::AnomalyStatus");
    WideWriter ww(p, wd, kWindows, dds::qos::window_writer());
    WideWriter fw(p, fd, kFeatures, dds::qos::stream_writer());
    WideWriter aw(p, ad, kAnomaly, dds::qos::stream_writer());
    const auto deadline = Clock::now() + 10s;
    while (Clock::now() < deadline && (ww.matched() < 1 || fw.matched() < 1 || aw.matched() < 1)) {
      std::this_thread::sleep_for(20ms);
    }
    r.note += "wide writers matched readers: windows " + std::to_string(ww.matched()) + ", features " +
              std::to_string(fw.matched()) + ", anomaly " + std::to_string(aw.matched()) + "; ";
    std::string mega(1u << 20, 'x');  // 1 MiB id
    std::string big(100'000, 'y');    // 100 kB surface id / detector name
    std::string ok = w_actuators_[0];
    Window base = malformed_base(ok, 256);
    std::vector<float>* ch = base.ch;
    // The sample points into `actuator` and `surface`: both must outlive its writes.
    auto wide_window = [&](const std::string& actuator, const std::string& surface) {
      phm_wide_PhaseCurrentWindow s{};
      s.actuator_id = const_cast<char*>(actuator.c_str());
      s.surface_id = const_cast<char*>(surface.c_str());
      s.test_id = base.test_id;
      s.flight_hours = base.flight_hours;
      s.sample_rate_hz = base.sample_rate_hz;
      s.role = phm_wide_ROLE_MONITORED;
      const auto seqs = idl::window_sequences(s);
      for (int k = 0; k < 9; ++k) idl::borrow_sequence(*seqs[k], ch[k]);
      return s;
    };
    auto put = [&](WideWriter& w, const void* s, Sent& sent) {
      if (write_retrying([&] { w.write(s); })) {
        ++sent.bad;
        ++sent.transport_dropped;
      } else {
        ++sent.write_timeouts;
      }
    };
    const std::string surface = "inj_surface";  // outlives the samples that point into it
    {
      auto s = wide_window(mega, surface);
      put(ww, &s, W);
      auto s2 = wide_window(ok, big);
      put(ww, &s2, W);
    }
    const Cursor k = fcur_[f_actuators_[0]];
    {
      phm_wide_FeatureSample s{};
      s.actuator_id = mega.data();
      s.test_id = k.test_id;
      s.flight_hours = k.flight_hours;
      s.fv = healthy_fv();
      put(fw, &s, F);
    }
    {
      phm_wide_AnomalyStatus s{};
      s.actuator_id = mega.data();
      s.test_id = k.test_id;
      s.flight_hours = k.flight_hours;
      s.confidence = 0.9;
      s.detected = true;
      s.detection_flight_hours = k.flight_hours;
      s.detector = big.data();
      s.feature = const_cast<char*>("fv");
      put(aw, &s, A);
      std::string okf = f_actuators_[0];
      s.actuator_id = okf.data();
      put(aw, &s, A);
    }
    // Let the wide writers deliver before their participant goes away.
    std::this_thread::sleep_for(500ms);
  }

  // Valid samples on the three topics at once, each from its own thread, as fast as the writers go
  // (reliable, KEEP_ALL: a writer blocks when its readers' acknowledgements lag).
  void flood(Sent& W, Sent& F, Sent& A) {
    flooding_ = true;
    std::vector<Window> templates;
    for (const std::string& a : w_actuators_) templates.push_back(valid_window(a, 0, 0.0, o_.window_samples, rng_));
    std::vector<double> fvs(1024);
    for (double& v : fvs) v = healthy_fv();
    const auto end = Clock::now() + std::chrono::duration<double>(o_.flood_s);
    auto on = [&](const char* topic) { return o_.flood_topics.find(topic) != std::string::npos; };
    std::thread tw([&] {
      if (!on(kWindows)) return;
      for (std::size_t k = 0; Clock::now() < end; ++k) {
        Window& w = templates[k % templates.size()];
        auto [id, h] = wcur_[w.actuator].next();
        w.test_id = id;
        w.flight_hours = h;
        put_window(w, W, false);
      }
    });
    std::thread tf([&] {
      if (!on(kFeatures)) return;
      for (std::size_t k = 0; Clock::now() < end; ++k) {
        const std::string& a = f_actuators_[k % f_actuators_.size()];
        auto [id, h] = fcur_.at(a).next();
        put_feature(feature_sample(a, id, h, fvs[k % fvs.size()]), F, false);
      }
    });
    // Non-detections, each with its own test id: phm-prognostics reads and drops them.
    std::thread ta([&] {
      if (!on(kAnomaly)) return;
      uint64_t id = 1'000'000;
      for (std::size_t k = 0; Clock::now() < end; ++k) {
        const std::string& a = f_actuators_[k % f_actuators_.size()];
        put_anomaly(anomaly_sample(a, ++id, 10.0, false), A, false);
      }
    });
    tw.join();
    tf.join();
    ta.join();
    flooding_ = false;
  }

  void print(const ClassReport& r) {
    std::ostringstream os;
    os << r.name << ":";
    for (const auto& [topic, s] : r.topics) {
      if (s.bad + s.good + s.write_timeouts == 0) continue;
      os << "  " << topic << " bad " << s.bad << " good " << s.good;
      if (s.transport_dropped) os << " (transport drops " << s.transport_dropped << ")";
      if (s.write_timeouts) os << " write timeouts " << s.write_timeouts;
    }
    if (o_.settle) {
      os << "  |";
      for (const auto& [svc, d] : r.delta) {
        os << "  " << svc << " rx " << d.received << " rej " << d.rejected << " pub " << d.published;
      }
      if (!r.settled) os << "  NOT SETTLED";
    }
    if (!r.note.empty()) os << "  [" << r.note << "]";
    std::cout << os.str() << std::endl;
  }

  void write_json() {
    nlohmann::json j;
    j["seed"] = o_.seed;
    j["settled"] = true;
    j["classes"] = nlohmann::json::array();
    nlohmann::json totals;
    for (const ClassReport& r : reports_) {
      nlohmann::json c;
      c["class"] = r.name;
      c["settled"] = r.settled;
      c["seconds"] = r.seconds;
      c["note"] = r.note;
      for (const auto& [topic, s] : r.topics) {
        c["sent"][topic] = {{"bad", s.bad},
                            {"good", s.good},
                            {"transport_dropped", s.transport_dropped},
                            {"write_timeouts", s.write_timeouts}};
        auto& t = totals[topic];
        if (t.is_null()) t = {{"bad", 0}, {"good", 0}, {"transport_dropped", 0}, {"write_timeouts", 0}};
        t["bad"] = t["bad"].get<uint64_t>() + s.bad;
        t["good"] = t["good"].get<uint64_t>() + s.good;
        t["transport_dropped"] = t["transport_dropped"].get<uint64_t>() + s.transport_dropped;
        t["write_timeouts"] = t["write_timeouts"].get<uint64_t>() + s.write_timeouts;
      }
      for (const auto& [svc, d] : r.delta) {
        c["observed"][svc] = {{"received", d.received},
                              {"rejected", d.rejected},
                              {"published", d.published},
                              {"last_rejection", d.last_rejection},
                              {"pid", d.pid},
                              {"state", d.state}};
      }
      if (!r.settled) j["settled"] = false;
      j["classes"].push_back(c);
    }
    j["totals"] = totals;
    std::ofstream out(o_.json_file);
    if (!out) throw std::runtime_error("cannot write '" + o_.json_file + "'");
    out << j.dump(2) << '\n';
  }

  const Options& o_;
  service::ServiceRuntime& rt_;
  std::mt19937_64 rng_;
  dds::Publisher<phm_PhaseCurrentWindow> windows_;
  dds::Publisher<phm_FeatureSample> features_;
  dds::Publisher<phm_AnomalyStatus> anomaly_;
  dds::Subscription<phm_ServiceStatus> status_;
  std::vector<std::string> w_actuators_, f_actuators_;
  std::map<std::string, Cursor> wcur_, fcur_;
  std::map<std::pair<std::string, std::string>, Counts> latest_;
  std::vector<ClassReport> reports_;
  std::atomic<bool> flooding_{false};
};

std::vector<std::string> parse_classes(const std::string& text) {
  if (text == "all") return kAllClasses;
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string c;
  while (std::getline(ss, c, ',')) {
    if (std::find(kAllClasses.begin(), kAllClasses.end(), c) == kAllClasses.end()) {
      throw service::ConfigError("unknown class '" + c + "'");
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  service::ShutdownSignals signals;
  Options o;
  CLI::App app{
      "phm-inject: every class of malformed sample on the input topics of phm-feature, phm-anomaly and "
      "phm-prognostics"};
  service::Parameters params("phm-inject");
  service::add_common_options(app, params, o.common);
  params.add_to(app);
  app.add_option("--classes", o.classes, "'all' or a comma-separated list of classes");
  app.add_option("--actuators", o.actuators, "valid actuators per topic (inj_w0.., inj_f0..)")
      ->check(CLI::Range(2, 64));
  app.add_option("--flood-s", o.flood_s, "duration of the flood, s")->check(CLI::NonNegativeNumber);
  app.add_option("--flood-topics", o.flood_topics, "topics the flood writes on, comma-separated");
  app.add_option("--oversize", o.oversize, "samples per sequence of an oversized window")->check(CLI::PositiveNumber);
  app.add_option("--window-samples", o.window_samples, "samples per channel of a valid window")
      ->check(CLI::Range(16, 1 << 20));
  app.add_flag("--settle", o.settle,
               "after each class, wait for the services' counters to stop moving and report them");
  app.add_option("--settle-quiet", o.settle_quiet_s, "seconds without a counter change that count as settled");
  app.add_option("--settle-timeout", o.settle_timeout_s, "seconds a class may take to settle");
  app.add_option("--json", o.json_file, "write the report as JSON to this file");
  app.add_option("--seed", o.seed, "seed of the generated samples");
  app.add_option("--first-test-id", o.first_test_id,
                 "first test id of every valid actuator (a later run: above the last)")
      ->check(CLI::PositiveNumber);
  PHM_CLI_PARSE(app, argc, argv);
  return service::guarded_main("phm-inject", [&] {
    service::load_config(params, o.common);
    service::setup_logging("phm-inject", o.common.log_level);
    const std::vector<std::string> classes = parse_classes(o.classes);
    service::ServiceRuntime rt("phm-inject", o.common, signals);
    Injector inj(o, rt);
    rt.ready();
    return inj.run(classes);
  });
}
