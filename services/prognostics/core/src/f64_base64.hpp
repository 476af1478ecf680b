// f64_base64.hpp (internal): arrays of doubles persisted exactly and compactly, as the base64 text of
// their IEEE 754 binary64 bytes, little-endian (RFC 4648 alphabet, padded). The particle cloud of a
// started track is 1500 doubles: as hex-float JSON strings it took ~0.4 ms to write and ~0.6 ms to
// read, the state writer's largest cost per batch (docs/history/performance-pipeline.md, "Third pass").
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace phm::prognostics::detail {

inline std::string encode_f64(const double* v, std::size_t n) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> bytes(8 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t b = std::bit_cast<std::uint64_t>(v[i]);  // byte k of the bits: (b >> 8k), on any host
    for (int k = 0; k < 8; ++k) bytes[8 * i + static_cast<std::size_t>(k)] = static_cast<unsigned char>(b >> (8 * k));
  }
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t w = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    out += kAlphabet[(w >> 18) & 63U];
    out += kAlphabet[(w >> 12) & 63U];
    out += kAlphabet[(w >> 6) & 63U];
    out += kAlphabet[w & 63U];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const std::uint32_t w = (std::uint32_t{bytes[i]} << 16) | (two ? std::uint32_t{bytes[i + 1]} << 8 : 0U);
    out += kAlphabet[(w >> 18) & 63U];
    out += kAlphabet[(w >> 12) & 63U];
    out += two ? kAlphabet[(w >> 6) & 63U] : '=';
    out += '=';
  }
  return out;
}

// nullopt on a character outside the alphabet, bad padding, or a length that is not whole doubles.
inline std::optional<std::vector<double>> decode_f64(std::string_view text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  if (text.size() % 4 != 0) return std::nullopt;
  std::vector<unsigned char> bytes;
  bytes.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const int pad = last ? (text[i + 3] == '=' ? (text[i + 2] == '=' ? 2 : 1) : 0) : 0;
    std::uint32_t w = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + static_cast<std::size_t>(k)];
      int v = 0;
      if (k >= 4 - pad) {
        if (c != '=') return std::nullopt;
      } else if ((v = value(c)) < 0) {
        return std::nullopt;
      }
      w = (w << 6) | static_cast<std::uint32_t>(v);
    }
    bytes.push_back(static_cast<unsigned char>(w >> 16));
    if (pad < 2) bytes.push_back(static_cast<unsigned char>(w >> 8));
    if (pad < 1) bytes.push_back(static_cast<unsigned char>(w));
  }
  if (bytes.size() % 8 != 0) return std::nullopt;
  std::vector<double> out(bytes.size() / 8);
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::uint64_t b = 0;
    for (int k = 7; k >= 0; --k) b = (b << 8) | bytes[8 * i + static_cast<std::size_t>(k)];
    out[i] = std::bit_cast<double>(b);
  }
  return out;
}

}  // namespace phm::prognostics::detail
