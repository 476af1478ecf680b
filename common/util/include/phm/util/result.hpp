// result.hpp: a minimal value-or-reason type for expected outcomes (C++20 has no std::expected).
//
// The cores' one error idiom: an operation that can fail on what comes from outside (a configuration
// object, a stored state, a file, a message) returns Result<T>, the value or the reason it was refused,
// and never throws for it. A check without a value (validate()) returns the first problem as
// std::optional<std::string>. Exceptions are left to broken contracts (a caller passing what validate()
// refuses) and to the configuration layer's service::ConfigError, which node_main turns into exit 78.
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

  Result() = default;
  Result(T v) : value(std::move(v)) {}  // NOLINT(google-explicit-constructor): `return value;` succeeds
  static Result success(T v) { return Result(std::move(v)); }
  static Result failure(std::string why) {
    Result r;
    r.error = std::move(why);
    return r;
  }
  bool ok() const { return value.has_value(); }
  bool has_value() const { return ok(); }
  explicit operator bool() const { return ok(); }
  // The value; only on success (as std::optional's).
  T& operator*() & { return *value; }
  const T& operator*() const& { return *value; }
  T&& operator*() && { return std::move(*value); }
  T* operator->() { return &*value; }
  const T* operator->() const { return &*value; }
};

}  // namespace phm::util
