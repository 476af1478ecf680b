// phm-watch: the operator's terminal view of the fleet and of the services on the bus.
//
//   phm-watch                 live fleet view, refreshed in place, sorted by urgency
//   phm-watch --once          the current state from the durable topics, then exit
//   phm-watch --services      the services seen on the bus, then exit
//   --json                    one JSON object per line instead of tables (for scripts)
#include "phm/common/idl_util.hpp"
#include "phm/common/service.hpp"
#include "phm/watch/fleet_view.hpp"

#include <iostream>

namespace {

using namespace phm;

struct Options {
  bool services = false;
  bool once = false;
  bool json = false;
  double wait_s = 2.0;
  double refresh_s = 1.0;

  void declare(service::Parameters& p) {
    p.add("services", services, "list the services seen on the bus and exit");
    p.add("once", once, "print the current state from the durable topics and exit");
    p.add("json", json, "write one JSON object per line instead of tables");
    p.add("wait_s", wait_s, "seconds to listen before --once/--services print").range(0.1, 600.0).flag("--wait");
    p.add("refresh_s", refresh_s, "seconds between refreshes of the live view").range(0.1, 60.0).flag("--refresh");
  }
  void finish(const service::Parameters&, service::CommonOptions&) {}
};

class Watcher {
 public:
  using Config = Options;
  Watcher(service::ServiceRuntime& rt, const Options& o)
      : rt_(rt),
        o_(o),
        status_(rt.participant(), dds::qos::status_reader()),
        features_(rt.participant(), dds::qos::latest_reader()),
        anomaly_(rt.participant(), dds::qos::latest_reader()),
        rul_(rt.participant(), dds::qos::latest_reader()) {
    rt.on_trigger(status_.condition(), [this] { drain_status(); });
    rt.on_trigger(features_.condition(), [this] { drain(features_); });
    rt.on_trigger(anomaly_.condition(), [this] { drain(anomaly_); });
    rt.on_trigger(rul_.condition(), [this] { drain(rul_); });
    const auto ms = [](double s) { return std::chrono::milliseconds(static_cast<int64_t>(s * 1000)); };
    if (o.services || o.once) {
      rt.every(ms(o.wait_s), [this] {
        print();
        rt_.request_stop(service::kExitOk);
      });
    } else {
      rt.every(ms(o.refresh_s), [this] { print(); });
    }
  }

 private:
  template <typename T>
  void drain(dds::Subscription<T>& sub) {
    const auto now = std::chrono::steady_clock::now();
    sub.reader().take_each([&](const T& s, const dds_sample_info_t&) { view_.apply(s, now); });
  }

  void drain_status() {
    const auto now = std::chrono::steady_clock::now();
    for (;;) {
      auto batch = status_.reader().take(64);
      for (std::size_t i = 0; i < batch.size(); ++i) {
        const phm_ServiceStatus& s = batch.sample(i);
        if (batch.valid(i) && s.state != phm_FINALIZED) {
          view_.apply(s, now);
        } else if (batch.info(i).instance_state != DDS_IST_ALIVE || s.state == phm_FINALIZED) {
          view_.remove_service(idl::get_string(s.service), idl::get_string(s.instance));
        }
      }
      if (batch.size() < 64) break;
    }
  }

  void print() {
    const auto now = std::chrono::steady_clock::now();
    if (o_.json) {
      nlohmann::json j = view_.to_json(now);
      if (o_.services) j.erase("actuators");
      std::cout << j.dump() << '\n' << std::flush;
      return;
    }
    if (o_.services) {
      std::cout << view_.render_services(now) << std::flush;
      return;
    }
    if (!o_.once) std::cout << "\033[H\033[2J";  // refresh in place
    std::cout << "phm fleet view (domain " << rt_.domain() << ")\n\n"
              << view_.render_table(now) << '\n'
              << view_.render_services(now) << std::flush;
  }

  service::ServiceRuntime& rt_;
  const Options& o_;
  dds::Subscription<phm_ServiceStatus> status_;
  dds::Subscription<phm_FeatureSample> features_;
  dds::Subscription<phm_AnomalyStatus> anomaly_;
  dds::Subscription<phm_RulEstimate> rul_;
  watch::FleetView view_;
};

}  // namespace

int main(int argc, char** argv) {
  return service::node_main<Watcher>(
      "phm-watch", "phm-watch: the operator's view of the fleet's health and of the services on the bus", argc, argv);
}
