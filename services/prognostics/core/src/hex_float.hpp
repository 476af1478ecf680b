// hex_float.hpp (internal): doubles persisted as C99 hex-float text ("1.8p+1"), exact, inf/nan included.
#pragma once

#include <cassert>
#include <charconv>
#include <stdexcept>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

namespace phm::prognostics::detail {

inline std::string hex(double v) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::hex);
  assert(r.ec == std::errc{});
  return std::string(buf, r.ptr);
}

inline double unhex(const nlohmann::json& j) {
  const std::string& s = j.get_ref<const std::string&>();
  double v = 0.0;
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::hex);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) throw std::invalid_argument("bad hex double: " + s);
  return v;
}

}  // namespace phm::prognostics::detail
