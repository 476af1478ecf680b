// json_io.cpp: JSON views of the phm.idl types (see json_io.hpp). Each type's fields are listed
// once, in an X-macro, and expanded into both directions so the two cannot drift apart.
#include "phm/common/json_io.hpp"

#include "phm/common/idl_util.hpp"

#include <cmath>
#include <limits>

namespace phm::json_io {

namespace {

using nlohmann::json;

template <std::size_t N>
void put_str(json& j, const char* key, const char (&v)[N]) {
  j[key] = idl::get_string(v);
}
template <typename T>
void put_num(json& j, const char* key, const T& v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) {
      j[key] = nullptr;  // JSON has no NaN/inf; null reads back as NaN
      return;
    }
  }
  j[key] = v;
}
template <typename T>
void put_enum(json& j, const char* key, const T& v) {
  j[key] = static_cast<int>(v);
}
void put_seq(json& j, const char* key, const dds_sequence_float& v, std::size_t) {
  const auto span = idl::view(v);
  j[key] = std::vector<float>(span.begin(), span.end());
}

template <std::size_t N>
void get_str(const json& j, const char* key, char (&v)[N]) {
  if (!j.contains(key)) return;
  if (!j.at(key).is_string()) throw JsonIoError(std::string("field '") + key + "' must be a string");
  if (!idl::set_string(v, j.at(key).get<std::string>())) {
    throw JsonIoError(std::string("field '") + key + "' longer than " + std::to_string(N - 1) + " characters");
  }
}
template <typename T>
void get_num(const json& j, const char* key, T& v) {
  if (!j.contains(key)) return;
  const json& x = j.at(key);
  if constexpr (std::is_floating_point_v<T>) {
    if (x.is_null()) {
      v = std::numeric_limits<T>::quiet_NaN();
      return;
    }
    if (x.is_string()) {  // "inf", "-inf", "nan" for tests of bad input
      const std::string s = x.get<std::string>();
      if (s == "inf")
        v = std::numeric_limits<T>::infinity();
      else if (s == "-inf")
        v = -std::numeric_limits<T>::infinity();
      else if (s == "nan")
        v = std::numeric_limits<T>::quiet_NaN();
      else
        throw JsonIoError(std::string("field '") + key + "' must be a number");
      return;
    }
  }
  if (std::is_same_v<T, bool> ? !x.is_boolean() : !x.is_number()) {
    throw JsonIoError(std::string("field '") + key + "' must be a " + (std::is_same_v<T, bool> ? "boolean" : "number"));
  }
  v = x.get<T>();
}
template <typename T>
void get_enum(const json& j, const char* key, T& v) {
  if (!j.contains(key)) return;
  if (!j.at(key).is_number_integer()) throw JsonIoError(std::string("field '") + key + "' must be an integer");
  v = static_cast<T>(j.at(key).get<int>());
}
void get_seq(const json& j, const char* key, dds_sequence_float& v, std::vector<float>& storage) {
  storage.clear();
  if (j.contains(key)) {
    if (!j.at(key).is_array()) throw JsonIoError(std::string("field '") + key + "' must be an array");
    for (const json& x : j.at(key)) {
      if (x.is_null())
        storage.push_back(std::numeric_limits<float>::quiet_NaN());
      else if (x.is_number())
        storage.push_back(x.get<float>());
      else if (x.is_string() && x.get<std::string>() == "inf")
        storage.push_back(std::numeric_limits<float>::infinity());
      else if (x.is_string() && x.get<std::string>() == "-inf")
        storage.push_back(-std::numeric_limits<float>::infinity());
      else
        throw JsonIoError(std::string("field '") + key + "' must hold numbers");
    }
  }
  idl::borrow_sequence(v, storage);
}

void put_segs(json& j, const char* key, const dds_sequence_phm_MissionSegment& v) {
  json a = json::array();
  for (uint32_t i = 0; v._buffer != nullptr && i < v._length; ++i) {
    const phm_MissionSegment& m = v._buffer[i];
    a.push_back({{"phase", static_cast<int>(m.phase)},
                 {"duration_h", m.duration_h},
                 {"ambient_start_c", m.ambient_start_c},
                 {"ambient_end_c", m.ambient_end_c},
                 {"load_fraction", m.load_fraction},
                 {"mission", m.mission}});
  }
  j[key] = a;
}
void get_segs(const json& j, const char* key, dds_sequence_phm_MissionSegment& v,
              std::vector<phm_MissionSegment>& storage) {
  storage.clear();
  if (j.contains(key)) {
    if (!j.at(key).is_array()) throw JsonIoError(std::string("field '") + key + "' must be an array");
    for (const json& x : j.at(key)) {
      phm_MissionSegment m{};
      get_enum(x, "phase", m.phase);
      get_num(x, "duration_h", m.duration_h);
      get_num(x, "ambient_start_c", m.ambient_start_c);
      get_num(x, "ambient_end_c", m.ambient_end_c);
      get_num(x, "load_fraction", m.load_fraction);
      get_num(x, "mission", m.mission);
      storage.push_back(m);
    }
  }
  v._maximum = v._length = static_cast<uint32_t>(storage.size());
  v._buffer = storage.empty() ? nullptr : storage.data();
  v._release = false;
}

}  // namespace

#define PHM_PUT(kind, field, ...) put_##kind(j, #field, s.field __VA_OPT__(, ) __VA_ARGS__);
#define PHM_GET(kind, field, ...) get_##kind(j, #field, out.sample.field __VA_OPT__(, ) __VA_ARGS__);
#define PHM_SEQ_PUT(field, idx) put_seq(j, #field, s.field, idx);
#define PHM_SEQ_GET(field, idx) get_seq(j, #field, out.sample.field, out.sequences[idx]);

// CType is a type: `(CType){}` would not compile.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define PHM_JSON_IO(CType, FIELDS, SEQS, SEQ_PUT, SEQ_GET)                   \
  json to_json(const CType& s) {                                             \
    json j = json::object();                                                 \
    FIELDS(PHM_PUT)                                                          \
    SEQS(SEQ_PUT)                                                            \
    return j;                                                                \
  }                                                                          \
  void from_json(const json& j, SampleHolder<CType>& out) {                  \
    if (!j.is_object()) throw JsonIoError("a sample must be a JSON object"); \
    out.sample = CType{};                                                    \
    FIELDS(PHM_GET)                                                          \
    SEQS(SEQ_GET)                                                            \
  }
// NOLINTEND(bugprone-macro-parentheses)

// The field tables, one line per topic: clang-format 14 does not reach a fixed point on them.
// clang-format off
#define PHM_NO_SEQS(X)

#define TEST_COMMAND_FIELDS(X) X(str, surface_id) X(num, test_id) X(enum, kind) X(str, monitored_actuator) \
  X(str, opposing_actuator) X(num, flight_hours) X(num, ambient_temp_c) X(num, seed) X(num, mission)
#define TEST_COMMAND_SEQS(X) X(segments)
#define PHM_SEGS_PUT(field) put_segs(j, #field, s.field);
#define PHM_SEGS_GET(field) get_segs(j, #field, out.sample.field, out.segments);
PHM_JSON_IO(phm_TestCommand, TEST_COMMAND_FIELDS, TEST_COMMAND_SEQS, PHM_SEGS_PUT, PHM_SEGS_GET)

#define WINDOW_FIELDS(X) X(str, actuator_id) X(num, test_id) X(num, flight_hours) X(num, sample_rate_hz) \
  X(str, surface_id) X(enum, role)
#define WINDOW_SEQS(X) X(i_a, 0) X(i_b, 1) X(i_c, 2) X(v_a, 3) X(v_b, 4) X(v_c, 5) X(ihat_a, 6) X(ihat_b, 7) X(ihat_c, 8)
PHM_JSON_IO(phm_PhaseCurrentWindow, WINDOW_FIELDS, WINDOW_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)

#define FORCE_FIELDS(X) X(str, actuator_id) X(num, test_id) X(num, step) X(num, time_s) X(num, force_n) \
  X(num, rod_position_m) X(num, rod_velocity_m_s) X(str, surface_id)
PHM_JSON_IO(phm_ForceSample, FORCE_FIELDS, PHM_NO_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)

#define FEATURE_FIELDS(X) X(str, actuator_id) X(num, test_id) X(num, flight_hours) X(num, f1) X(num, f2) \
  X(num, f3) X(num, fv) X(num, i_neg_a) X(num, i_pos_a) X(num, neg_seq_ratio) X(num, z_neg_ohm)
PHM_JSON_IO(phm_FeatureSample, FEATURE_FIELDS, PHM_NO_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)

#define ANOMALY_FIELDS(X) X(str, actuator_id) X(num, test_id) X(num, flight_hours) X(num, confidence) \
  X(num, detected) X(num, detection_flight_hours) X(str, detector) X(str, feature)
PHM_JSON_IO(phm_AnomalyStatus, ANOMALY_FIELDS, PHM_NO_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)

#define RUL_FIELDS(X) X(str, actuator_id) X(num, test_id) X(num, flight_hours) X(num, rul_p05_h) \
  X(num, rul_p50_h) X(num, rul_p95_h) X(num, valid) X(num, eol_p50_h) X(num, model_a) X(num, model_b) \
  X(num, model_c) X(num, model_d) X(num, threshold) X(str, feature) X(num, model_origin_h) X(str, model) \
  X(num, exposure_h) X(num, log_fault_ratio) X(num, rate_per_exposure_h)
PHM_JSON_IO(phm_RulEstimate, RUL_FIELDS, PHM_NO_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)

#define STATUS_FIELDS(X) X(str, service) X(str, instance) X(enum, state) X(num, received) X(num, rejected) \
  X(num, published) X(str, last_rejection) X(num, pid) X(num, uptime_s) X(str, host)
PHM_JSON_IO(phm_ServiceStatus, STATUS_FIELDS, PHM_NO_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)

#define TRUTH_FIELDS(X) X(str, actuator_id) X(num, test_id) X(num, flight_hours) X(num, fault_ratio_a) \
  X(num, fault_ratio_b) X(num, fault_ratio_c) X(num, magnet_health) X(num, transmission_efficiency_factor) \
  X(num, winding_temp_c) X(num, aborted) X(str, abort_reason)
PHM_JSON_IO(phm_SimTruth, TRUTH_FIELDS, PHM_NO_SEQS, PHM_SEQ_PUT, PHM_SEQ_GET)
// clang-format on

const char* to_string(phm_LifecycleState s) {
  switch (s) {
    case phm_UNCONFIGURED: return "unconfigured";
    case phm_INACTIVE: return "inactive";
    case phm_ACTIVE: return "active";
    case phm_FINALIZED: return "finalized";
  }
  return "unknown";
}

}  // namespace phm::json_io
