// result.hpp: a minimal value-or-reason type for expected outcomes (C++20 has no std::expected).
// Header-only and dependency-free, for the pure core libraries (target phm::util).
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace phm::util {

template <class T>
struct Result {
  std::optional<T> value;  // set on success
  std::string error;       // the reason when value is empty

  static Result success(T v) { return Result{std::move(v), {}}; }
  static Result failure(std::string why) { return Result{std::nullopt, std::move(why)}; }
  bool ok() const { return value.has_value(); }
  explicit operator bool() const { return ok(); }
};

}  // namespace phm::util
