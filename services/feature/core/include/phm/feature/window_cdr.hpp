// window_cdr.hpp: a received phm::PhaseCurrentWindow read in place from its serialised form.
//
// phm-feature takes windows as Cyclone holds them after reception (dds_takecdr): the CDR of the
// sample, which Cyclone has already checked against the type and put into this host's byte order.
// Deserialising a window (dds_take) copies its nine sequences, 180 kB at 5000 samples a channel, out
// of that buffer; this reader makes a WindowView whose spans point into it instead.
//
// The layout is that of idl/phm.idl's PhaseCurrentWindow (final extensibility): actuator_id
// (string<64>), test_id (uint64), flight_hours, sample_rate_hz (double), the nine sequence<float>
// i_a .. ihat_c, surface_id (string<64>), role (enum, 32 bits), after a 4-byte encapsulation header:
//  - XCDR1 (identifier CDR_LE, 00 01): 8-byte members aligned to 8 from the start of the data;
//  - XCDR2 (identifier CDR2_LE, 00 07): alignment at most 4; a sequence of a primitive type and a
//    final struct have no DHEADER.
// A string is a uint32 length including the terminating NUL, then its bytes; a sequence a uint32
// count, then its elements. The bytes are untrusted: every length is checked against what is left,
// a string must end with its NUL within its bound, a float must be aligned for reading in place.
// Anything else (another encoding, big-endian data or host, a misaligned buffer) gives nullopt, and
// the caller deserialises the sample the ordinary way instead, so what is accepted is never wider
// than what Cyclone's deserialiser accepts.
#pragma once

#include "phm/feature/window.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace phm::feature {

struct CdrWindow {
  WindowView view;  // actuator id, test id, flight hours, sample rate, the nine channels
  std::string_view surface_id;
  std::uint32_t role = 0;  // phm::ActuatorRole
};

// The window in `bytes` (encapsulation header included); the views alias `bytes`.
std::optional<CdrWindow> read_window_cdr(std::span<const std::byte> bytes);

}  // namespace phm::feature
