// result.hpp: a minimal value-or-reason type for expected outcomes (C++20 has no std::expected).
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace phm::anomaly {

template <class T>
struct Result {
  std::optional<T> value;  // set on success
  std::string error;       // the reason when value is empty

  static Result success(T v) { return Result{std::move(v), {}}; }
  static Result failure(std::string why) { return Result{std::nullopt, std::move(why)}; }
  bool ok() const { return value.has_value(); }
  explicit operator bool() const { return ok(); }
};

}  // namespace phm::anomaly
