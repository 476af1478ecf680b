// json_io.hpp: JSON views of every phm.idl type, for phm-watch --json, the probe tool and tests.
//
// to_json is total. from_json fills a sample from a JSON object (missing fields keep their zero
// value) and reports fields that do not fit (string too long, wrong type) as JsonIoError; float
// sequences are stored in the SampleHolder, which the sample points into, so the holder must
// outlive the write of the sample.
#pragma once

#include "phm.h"

#include <nlohmann/json.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace phm::json_io {

class JsonIoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

nlohmann::json to_json(const phm_TestCommand& s);
nlohmann::json to_json(const phm_PhaseCurrentWindow& s);
nlohmann::json to_json(const phm_ForceSample& s);
nlohmann::json to_json(const phm_FeatureSample& s);
nlohmann::json to_json(const phm_AnomalyStatus& s);
nlohmann::json to_json(const phm_RulEstimate& s);
nlohmann::json to_json(const phm_ServiceStatus& s);
nlohmann::json to_json(const phm_SimTruth& s);

// Storage for a sample built from JSON: the C struct plus the vectors its sequences point into.
template <typename T>
struct SampleHolder {
  T sample{};
  std::array<std::vector<float>, 9> sequences;
  std::vector<phm_MissionSegment> segments;
};

void from_json(const nlohmann::json& j, SampleHolder<phm_TestCommand>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_PhaseCurrentWindow>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_ForceSample>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_FeatureSample>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_AnomalyStatus>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_RulEstimate>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_ServiceStatus>& out);
void from_json(const nlohmann::json& j, SampleHolder<phm_SimTruth>& out);

const char* to_string(phm_LifecycleState s);

}  // namespace phm::json_io
