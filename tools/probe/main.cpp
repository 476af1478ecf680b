// phm-probe: publishes samples given as JSON on any phm topic, or waits for samples on one and
// prints them as JSON lines. Integration tests use it as an independent process at either end of
// a topic; operators use it to inspect or inject by hand.
//
//   phm-probe publish --topic phm_feature --json '{"actuator_id":"ema1","test_id":1,"f1":5.2}'
//   phm-probe publish --topic phm_phase_currents --file windows.jsonl   (one sample per line)
//   phm-probe expect  --topic phm_feature --count 3 --timeout 10
// Exit codes: 0 ok, 1 runtime failure or timeout, 78 bad usage or configuration.
#include "phm/common/json_io.hpp"
#include "phm/common/service.hpp"
#include "phm/common/topic_registry.hpp"

#include <fstream>
#include <iostream>

namespace {

using namespace phm;

struct Options {
  service::CommonOptions common;
  std::string topic;
  std::string json_text;
  std::string file;
  int count = 1;
  int repeat = 1;
  double timeout_s = 10.0;
  int wait_readers = 1;
  bool latest = false;
  std::string match_text;
};

std::vector<nlohmann::json> read_samples(const Options& o) {
  std::vector<nlohmann::json> out;
  try {
    if (!o.json_text.empty()) out.push_back(nlohmann::json::parse(o.json_text));
    if (!o.file.empty()) {
      std::ifstream in(o.file);
      if (!in) throw service::ConfigError("cannot open '" + o.file + "'");
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        if (line.empty()) continue;
        try {
          out.push_back(nlohmann::json::parse(line));
        } catch (const nlohmann::json::parse_error& e) {
          throw service::ConfigError(o.file + ":" + std::to_string(n) + ": " + e.what());
        }
      }
    }
  } catch (const nlohmann::json::parse_error& e) {
    throw service::ConfigError(std::string("--json: ") + e.what());
  }
  if (out.empty()) throw service::ConfigError("nothing to publish: give --json or --file");
  return out;
}

template <typename T>
int publish(const Options& o, service::ServiceRuntime& rt) {
  std::vector<json_io::SampleHolder<T>> holders(1);
  std::vector<nlohmann::json> samples = read_samples(o);
  dds::Publisher<T> pub(rt.participant());
  // Wait for the expected readers so that volatile topics do not lose the samples.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout_s);
  while (pub.writer().matched_readers() < static_cast<uint32_t>(o.wait_readers)) {
    if (std::chrono::steady_clock::now() > deadline || rt.stopping()) {
      spdlog::error("no reader matched on {} within {} s", dds::TopicTraits<T>::kName, o.timeout_s);
      return service::kExitFailure;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (int r = 0; r < o.repeat; ++r) {
    for (const nlohmann::json& j : samples) {
      json_io::SampleHolder<T> h;
      try {
        json_io::from_json(j, h);
      } catch (const json_io::JsonIoError& e) {
        throw service::ConfigError(e.what());
      }
      pub.write(h.sample);
      rt.count_published();
    }
  }
  if (!pub.writer().wait_for_acks(
          std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(o.timeout_s)))) {
    spdlog::error("samples on {} not acknowledged within {} s", dds::TopicTraits<T>::kName, o.timeout_s);
    return service::kExitFailure;
  }
  return service::kExitOk;
}

template <typename T>
int expect(const Options& o, service::ServiceRuntime& rt) {
  dds::Subscription<T> sub(rt.participant(), o.latest ? dds::qos::latest_reader() : dds::TopicTraits<T>::reader_qos());
  nlohmann::json match = nlohmann::json::object();
  if (!o.match_text.empty()) {
    try {
      match = nlohmann::json::parse(o.match_text);
    } catch (const nlohmann::json::parse_error& e) {
      throw service::ConfigError(std::string("--match: ") + e.what());
    }
  }
  int got = 0;
  rt.on_trigger(sub.condition(), [&] {
    sub.reader().take_each([&](const T& s, const dds_sample_info_t&) {
      if (got >= o.count) return;
      const nlohmann::json j = json_io::to_json(s);
      for (const auto& [k, v] : match.items()) {
        if (!j.contains(k) || j.at(k) != v) return;  // not one of the samples we wait for
      }
      std::cout << j.dump() << '\n' << std::flush;
      if (++got >= o.count) rt.request_stop(service::kExitOk);
    });
  });
  const auto timeout = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(o.timeout_s));
  rt.every(timeout, [&] {
    spdlog::error("received {} of {} samples on {} within {} s", got, o.count, dds::TopicTraits<T>::kName, o.timeout_s);
    rt.request_stop(service::kExitFailure);
  });
  rt.ready();
  return rt.run();
}

}  // namespace

int main(int argc, char** argv) {
  phm::service::ShutdownSignals signals;
  Options o;
  CLI::App app{"phm-probe: publish JSON samples on a phm topic, or print the samples received on one"};
  app.require_subcommand(1);
  phm::service::Parameters params("phm-probe");
  phm::service::add_common_options(app, params, o.common);
  params.add_to(app);
  auto* pub = app.add_subcommand("publish", "publish samples given as JSON");
  pub->add_option("--topic", o.topic, "topic name")->required();
  pub->add_option("--json", o.json_text, "one sample as a JSON object");
  pub->add_option("--file", o.file, "JSON lines file, one sample per line");
  pub->add_option("--repeat", o.repeat, "publish the samples this many times")->check(CLI::PositiveNumber);
  pub->add_option("--wait-readers", o.wait_readers, "matched readers to wait for before publishing");
  pub->add_option("--timeout", o.timeout_s, "seconds to wait for readers and acknowledgements");
  auto* exp = app.add_subcommand("expect", "wait for samples and print them as JSON lines");
  exp->add_option("--topic", o.topic, "topic name")->required();
  exp->add_option("--count", o.count, "samples to wait for")->check(CLI::PositiveNumber);
  exp->add_option("--timeout", o.timeout_s, "seconds before giving up (exit 1)");
  exp->add_option("--match", o.match_text, "count only samples whose fields equal this JSON object's");
  exp->add_flag("--latest", o.latest, "read as a dashboard does: the newest sample per key");
  PHM_CLI_PARSE(app, argc, argv);

  return phm::service::guarded_main("phm-probe", [&] {
    phm::service::load_config(params, o.common);
    phm::service::setup_logging("phm-probe", o.common.log_level);
    phm::service::ServiceRuntime rt("phm-probe", o.common, signals);
    int rc = phm::service::kExitConfig;
    const bool known = phm::dds::with_topic_type(o.topic, [&]<typename T>() {
      rc = pub->parsed() ? publish<T>(o, rt) : expect<T>(o, rt);
    });
    if (!known) throw phm::service::ConfigError("unknown topic '" + o.topic + "'");
    return rc;
  });
}
