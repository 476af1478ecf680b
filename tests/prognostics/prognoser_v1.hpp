// prognoser_v1.hpp (tests): a Prognoser's JSON as the previous release wrote it, format /1, with the
// arrays (window, particles) as JSON arrays of hex-float strings instead of base64 of their bytes.
#pragma once

#include "phm/prognostics/prognoser.hpp"

#include "f64_base64.hpp"  // services/prognostics/core/src (internal)
#include "hex_float.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace phm::prognostics::test {

inline nlohmann::json as_prognoser_format_v1(nlohmann::json j) {
  auto to_hex = [](const nlohmann::json& b64) {
    const std::optional<std::vector<double>> v = detail::decode_f64(b64.get<std::string>());
    nlohmann::json a = nlohmann::json::array();
    for (double x : *v) a.push_back(detail::hex(x));
    return a;
  };
  j["format"] = Prognoser::kFormatV1;
  for (const char* k : {"window_t_h", "window_y"}) j[k] = to_hex(j[k]);
  for (const char* k : {"level", "rate", "weight"}) j["particles"][k] = to_hex(j["particles"][k]);
  return j;
}

}  // namespace phm::prognostics::test
