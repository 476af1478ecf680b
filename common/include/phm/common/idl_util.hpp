// idl_util.hpp: small, allocation-aware helpers between idlc's C types and C++.
//
// Bounded IDL strings are char[N+1] arrays in C; sequences are {_maximum,_length,_buffer,_release}.
// A writer can point a sequence at a std::vector's storage without copying (borrow_sequence, with
// _release = false so Cyclone never frees it); a reader views a loaned sequence as a std::span.
#pragma once

#include "phm.h"

#include <array>
#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace phm::idl {

// Copies `value` into a bounded IDL string; returns false (and writes nothing) if it does not fit.
template <std::size_t N>
bool set_string(char (&dst)[N], std::string_view value) {
  if (value.size() >= N) return false;
  std::memcpy(dst, value.data(), value.size());
  dst[value.size()] = '\0';
  return true;
}

// Reads a bounded IDL string that may come from an untrusted writer (not necessarily terminated).
template <std::size_t N>
std::string get_string(const char (&src)[N]) {
  return std::string(src, strnlen(src, N));
}

inline std::span<const float> view(const dds_sequence_float& seq) {
  if (seq._buffer == nullptr || seq._length == 0) return {};
  return {seq._buffer, seq._length};
}

// Points `seq` at `data` for the duration of one write; `data` must outlive the write call.
inline void borrow_sequence(dds_sequence_float& seq, const std::vector<float>& data) {
  seq._maximum = static_cast<uint32_t>(data.size());
  seq._length = static_cast<uint32_t>(data.size());
  seq._buffer = data.empty() ? nullptr : const_cast<float*>(data.data());
  seq._release = false;
}

// The nine channels of a window, i_a .. ihat_c, in the IDL's order (idl/phm.idl): of a
// phm_PhaseCurrentWindow, const or not, or of a type with the same members (phm-inject's wide one).
template <class Window>
std::array<decltype(&std::declval<Window&>().i_a), 9> window_sequences(Window& w) {
  return {&w.i_a, &w.i_b, &w.i_c, &w.v_a, &w.v_b, &w.v_c, &w.ihat_a, &w.ihat_b, &w.ihat_c};
}

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace phm::idl
