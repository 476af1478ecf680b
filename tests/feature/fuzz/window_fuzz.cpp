// window_fuzz.cpp: libFuzzer target over window validation, the test-id tracker, feature extraction and
// the in-place reading of a received window's CDR.
//
// Bytes become a window (id, test id, flight hours, sample rate, nine channels whose lengths and contents
// come from the input: raw float bits, so NaN, infinities, denormals and extremes, or a synthetic
// three-phase set with raw perturbations, so the phasor path is reached). Whatever the input: no crash,
// no sanitizer report, and every accepted window gives features that satisfy their invariants (finite
// non-negative f1..f3; sequence features NaN or finite and non-negative). A violated invariant traps.
//
// PHM_FUZZ_CANARY=1 in the environment turns an input starting with 'X' into a heap overflow; the
// feature_fuzz_canary test uses it to prove that this harness and its runner fail on a real crash.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "phm/feature/features.hpp"
#include "phm/feature/test_id_tracker.hpp"
#include "phm/feature/window_cdr.hpp"

namespace {

class Bytes {
 public:
  Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  template <class T>
  T take() {
    T v{};
    const std::size_t k = std::min(sizeof(T), n_ - pos_);
    std::memcpy(&v, d_ + pos_, k);
    pos_ += k;
    return v;
  }
  std::size_t left() const { return n_ - pos_; }

 private:
  const std::uint8_t* d_;
  std::size_t n_, pos_ = 0;
};

void check(bool invariant) {
  if (!invariant) __builtin_trap();
}

bool nan_or_nonnegative_finite(double x) { return std::isnan(x) || (std::isfinite(x) && x >= 0.0); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool canary = std::getenv("PHM_FUZZ_CANARY") != nullptr;
  if (canary && size > 0 && data[0] == 'X') {
    std::vector<float> small(4);
    volatile float sink = small.data()[4 + data[size - 1]];  // heap-buffer-overflow by design
    (void)sink;
  }

  // The tracker's JSON reader sees the raw bytes too.
  (void)phm::feature::TestIdTracker::from_json(std::string_view(reinterpret_cast<const char*>(data), size));

  // The bytes as a received window read in place (window_cdr.hpp): as they are, and after an XCDR1 or
  // XCDR2 header so that the reader's body is reached at once. Whatever is accepted lies inside the
  // buffer (exact-size, so ASan sees a read beyond it) and goes through validation and the features.
  for (int variant = 0; variant < 3; ++variant) {
    std::vector<std::byte> cdr;
    if (variant > 0)
      cdr = {std::byte{0x00}, std::byte{variant == 1 ? std::uint8_t{0x01} : std::uint8_t{0x07}}, std::byte{0x00},
             std::byte{0x00}};
    cdr.insert(cdr.end(), reinterpret_cast<const std::byte*>(data), reinterpret_cast<const std::byte*>(data) + size);
    const auto* lo = cdr.data();
    const auto* hi = cdr.data() + cdr.size();
    if (const auto got = phm::feature::read_window_cdr(cdr)) {
      const phm::feature::WindowView& v = got->view;
      for (std::span<const float> c : {v.i_a, v.i_b, v.i_c, v.v_a, v.v_b, v.v_c, v.ihat_a, v.ihat_b, v.ihat_c}) {
        check(c.empty() || (reinterpret_cast<const std::byte*>(c.data()) >= lo &&
                            reinterpret_cast<const std::byte*>(c.data() + c.size()) <= hi));
      }
      for (std::string_view t : {v.actuator_id, got->surface_id}) {
        check(t.empty() || (reinterpret_cast<const std::byte*>(t.data()) >= lo &&
                            reinterpret_cast<const std::byte*>(t.data() + t.size()) < hi));
      }
      phm::feature::ValidationLimits cdr_limits;
      cdr_limits.max_samples = 4096;
      if (!phm::feature::validate_window(v, cdr_limits)) {
        const phm::feature::Features f = phm::feature::compute_features(v, phm::feature::FeatureOptions{});
        check(std::isfinite(f.f1) && f.f1 >= 0.0);
      }
    }
  }

  Bytes in(data, size);
  const auto flags = in.take<std::uint16_t>();
  const std::size_t id_len = in.take<std::uint8_t>() % 80;
  std::string id;
  for (std::size_t k = 0; k < id_len; ++k) id.push_back(static_cast<char>(in.take<std::uint8_t>()));
  if (flags & 0x1) id = "ema_left";
  const auto test_id = in.take<std::uint64_t>();
  double flight_hours = in.take<double>();
  double fs = in.take<double>();
  if (flags & 0x2) flight_hours = 12.5;
  if (flags & 0x4) fs = 100.0 + (in.take<std::uint16_t>() % 20000);

  // Channel lengths: one common length, each channel optionally off by a little or empty.
  const std::size_t n = in.take<std::uint16_t>() % 4096;
  std::vector<float> ch[9];
  for (int c = 0; c < 9; ++c) {
    const auto tweak = in.take<std::uint8_t>();
    std::size_t len = n;
    if ((tweak & 0xe0) == 0xe0) len = (tweak & 0x10) ? n + 1 + (tweak & 0x3) : (n > 0 ? n - 1 : 0);
    if (c >= 3 && !(flags & (c < 6 ? 0x8 : 0x10))) len = 0;  // voltages / î absent
    ch[c].resize(len);
  }
  // Contents: a synthetic three-phase set (so the phasor path is exercised) or raw float bits.
  const bool synthetic = flags & 0x20;
  const double cycles = 0.1 + (in.take<std::uint16_t>() % 2000) / 10.0;
  const double amp[3] = {1.0 + in.take<std::uint8_t>() / 64.0, 1.0 + in.take<std::uint8_t>() / 64.0,
                         1.0 + in.take<std::uint8_t>() / 64.0};
  for (int c = 0; c < 9; ++c) {
    for (std::size_t k = 0; k < ch[c].size(); ++k) {
      if (synthetic) {
        const double th = 2.0 * std::numbers::pi * cycles * static_cast<double>(k) /
                          static_cast<double>(std::max<std::size_t>(n, 1));
        ch[c][k] = static_cast<float>(amp[c % 3] * std::cos(th - 2.0 * std::numbers::pi * (c % 3) / 3.0));
        if (in.left() > 0 && (k % 64) == 0) ch[c][k] += in.take<std::int8_t>() / 16.0f;
      } else {
        ch[c][k] = in.left() >= sizeof(float) ? in.take<float>() : static_cast<float>(k % 7) - 3.0f;
      }
    }
  }

  phm::feature::WindowView w;
  w.actuator_id = id;
  w.test_id = test_id;
  w.flight_hours = flight_hours;
  w.sample_rate_hz = fs;
  w.i_a = ch[0];
  w.i_b = ch[1];
  w.i_c = ch[2];
  w.v_a = ch[3];
  w.v_b = ch[4];
  w.v_c = ch[5];
  w.ihat_a = ch[6];
  w.ihat_b = ch[7];
  w.ihat_c = ch[8];

  phm::feature::ValidationLimits limits;
  limits.max_samples = 4096;
  if (flags & 0x40) limits.allowed_actuators = {"ema_left", "ema_right"};
  phm::feature::TestIdTracker tracker(4);
  const auto rejection = phm::feature::validate_and_track(w, limits, tracker);
  if (rejection) {
    check(!rejection->message.empty());
    check(phm::feature::to_string(rejection->reason) != "unknown_reason");
    return 0;
  }
  // Accepted once: the same id again must be rejected as repeated.
  const auto again = phm::feature::validate_and_track(w, limits, tracker);
  check(again.has_value() && again->reason == phm::feature::RejectionReason::kRepeatedTestId);
  // A JSON round trip of the tracker is exact.
  const auto restored = phm::feature::TestIdTracker::from_json(tracker.to_json());
  check(restored.ok() && *restored.value == tracker);

  phm::feature::FeatureOptions options;
  options.fv_std = (flags & 0x80) ? phm::feature::StdKind::kPopulation : phm::feature::StdKind::kSample;
  options.min_cycles = (flags & 0x100) ? 0.5 : 1.0;
  options.v_off_v = (flags & 0x200) ? 1e-3 : 0.1;
  const phm::feature::Features f = phm::feature::compute_features(w, options);
  check(std::isfinite(f.f1) && f.f1 >= 0.0);
  check(std::isfinite(f.f2) && f.f2 >= 0.0);
  check(std::isfinite(f.f3) && f.f3 >= 0.0);
  check(w.has_voltages() && w.has_theoretical_currents() ? std::isfinite(f.fv) && f.fv >= 0.0 : std::isnan(f.fv));
  for (double x : {f.i_pos_a, f.i_neg_a, f.neg_seq_ratio, f.z_neg_ohm}) check(nan_or_nonnegative_finite(x));
  check(std::isnan(f.fundamental_hz) || std::isfinite(f.fundamental_hz));
  for (std::string_view name : phm::feature::kFeatureNames) {
    check(phm::feature::feature_value(f, name).has_value());
  }
  return 0;
}
