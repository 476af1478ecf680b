// window_cdr.cpp: see window_cdr.hpp.
#include "phm/feature/window_cdr.hpp"

#include <bit>
#include <cstring>

namespace phm::feature {

namespace {

constexpr std::uint32_t kMaxStringBytes = 64 + 1;  // string<kMaxIdLength> and its NUL

class CdrReader {
 public:
  CdrReader(const std::byte* data, std::size_t size, std::size_t max_align)
      : data_(data), size_(size), max_align_(max_align) {}

  bool u32(std::uint32_t& v) { return scalar(v); }
  bool u64(std::uint64_t& v) { return scalar(v); }
  bool f64(double& v) { return scalar(v); }

  bool string(std::string_view& s) {
    std::uint32_t len = 0;
    if (!u32(len) || len < 1 || len > kMaxStringBytes || len > size_ - pos_) return false;
    const char* p = reinterpret_cast<const char*>(data_ + pos_);
    if (p[len - 1] != '\0') return false;
    s = std::string_view(p, strnlen(p, len));  // up to the first NUL, as the deserialised char array
    pos_ += len;
    return true;
  }

  bool floats(std::span<const float>& s) {
    std::uint32_t count = 0;
    if (!u32(count)) return false;
    const std::uint64_t bytes = std::uint64_t{count} * sizeof(float);
    if (bytes > size_ - pos_) return false;
    const std::byte* p = data_ + pos_;
    if (reinterpret_cast<std::uintptr_t>(p) % alignof(float) != 0) return false;
    s = std::span<const float>(reinterpret_cast<const float*>(p), count);
    pos_ += static_cast<std::size_t>(bytes);
    return true;
  }

  std::size_t left() const { return size_ - pos_; }

 private:
  template <class T>
  bool scalar(T& v) {
    const std::size_t align = sizeof(T) < max_align_ ? sizeof(T) : max_align_;
    const std::size_t at = (pos_ + align - 1) / align * align;
    if (at > size_ || sizeof(T) > size_ - at) return false;
    std::memcpy(&v, data_ + at, sizeof(T));
    pos_ = at + sizeof(T);
    return true;
  }

  const std::byte* data_;
  std::size_t size_;
  std::size_t max_align_;
  std::size_t pos_ = 0;
};

}  // namespace

std::optional<CdrWindow> read_window_cdr(std::span<const std::byte> bytes) {
  if constexpr (std::endian::native != std::endian::little) return std::nullopt;
  if (bytes.size() < 4 || bytes[0] != std::byte{0x00}) return std::nullopt;
  std::size_t max_align = 0;
  if (bytes[1] == std::byte{0x01}) {
    max_align = 8;  // CDR_LE: XCDR1
  } else if (bytes[1] == std::byte{0x07}) {
    max_align = 4;  // CDR2_LE: XCDR2, plain (final)
  } else {
    return std::nullopt;
  }
  CdrReader in(bytes.data() + 4, bytes.size() - 4, max_align);
  CdrWindow w;
  WindowView& v = w.view;
  if (!in.string(v.actuator_id) || !in.u64(v.test_id) || !in.f64(v.flight_hours) || !in.f64(v.sample_rate_hz)) {
    return std::nullopt;
  }
  for (std::span<const float>* c : v.channels()) {
    if (!in.floats(*c)) return std::nullopt;
  }
  if (!in.string(w.surface_id) || !in.u32(w.role)) return std::nullopt;
  // What follows the last member can only be padding to a multiple of 4 (XCDR2's options).
  if (in.left() > 3) return std::nullopt;
  return w;
}

}  // namespace phm::feature
