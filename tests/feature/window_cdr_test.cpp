// window_cdr_test.cpp: phm-feature's in-place reading of a received window (window_cdr.hpp) against
// Cyclone's own serialisation. Windows of many shapes go through a writer and a reader in one process
// (its own DDS domains), in XCDR1 and XCDR2, and are taken in serialised form (dds::SerializedSamples):
// read in place they must give exactly what Cyclone's deserialiser gives. Then every truncation and a
// set of corruptions of those bytes must be refused (nullopt), never read beyond them.
#include "phm/feature/window_cdr.hpp"
#include "phm/common/dds.hpp"
#include "phm/common/dds_serialized.hpp"
#include "phm/common/idl_util.hpp"
#include "phm/common/topics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace phm::feature {
namespace {

// This executable's own domains, one per encoding: ctest runs the two cases as two processes at
// once, and on one domain each one's reader would also receive the other's windows.
dds_domainid_t domain_of(dds_data_representation_id_t repr) {
  return repr == DDS_DATA_REPRESENTATION_XCDR1 ? 230 : 231;
}

struct Shape {
  std::string actuator, surface;
  std::size_t lengths[9];
  phm_ActuatorRole role;
};

// Channel c of a window: distinct values, NaN and infinities included, so a swapped or shifted
// channel cannot compare equal.
std::vector<float> channel(std::size_t c, std::size_t n) {
  std::vector<float> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = static_cast<float>(c) * 1000.0f + static_cast<float>(k) * 0.25f;
  if (n > 3) {
    x[1] = std::numeric_limits<float>::quiet_NaN();
    x[2] = std::numeric_limits<float>::infinity();
    x[3] = -std::numeric_limits<float>::denorm_min();
  }
  return x;
}

bool same_bits(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size_bytes()) == 0);
}

void expect_same(const CdrWindow& got, const WindowView& want, std::string_view surface, uint32_t role) {
  EXPECT_EQ(got.view.actuator_id, want.actuator_id);
  EXPECT_EQ(got.view.test_id, want.test_id);
  // Bit for bit (NaN payloads, -0.0): the object representation is what the CDR round trip must keep.
  // NOLINTBEGIN(bugprone-suspicious-memory-comparison)
  EXPECT_EQ(std::memcmp(&got.view.flight_hours, &want.flight_hours, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&got.view.sample_rate_hz, &want.sample_rate_hz, sizeof(double)), 0);
  // NOLINTEND(bugprone-suspicious-memory-comparison)
  const auto g = got.view.channels();
  const auto w = want.channels();
  for (int c = 0; c < 9; ++c) EXPECT_TRUE(same_bits(g[c], w[c])) << "channel " << c;
  EXPECT_EQ(got.surface_id, surface);
  EXPECT_EQ(got.role, role);
}

class WindowCdr : public ::testing::TestWithParam<dds_data_representation_id_t> {};

TEST_P(WindowCdr, ReadInPlaceIsWhatCycloneDeserialisesAndDamagedBytesAreRefused) {
  const dds_data_representation_id_t repr = GetParam();
  const dds::Participant p(domain_of(repr), std::string("file://") + PHM_DDS_CONFIG);
  dds::Qos wq = dds::TopicTraits<phm_PhaseCurrentWindow>::writer_qos();
  dds::Qos rq = dds::TopicTraits<phm_PhaseCurrentWindow>::reader_qos();
  dds_qset_data_representation(const_cast<dds_qos_t*>(wq.get()), 1, &repr);
  const dds::Topic<phm_PhaseCurrentWindow> topic(p);
  dds::Writer<phm_PhaseCurrentWindow> writer(p, topic, wq);
  dds::Reader<phm_PhaseCurrentWindow> reader(p, topic, rq);

  const std::vector<Shape> shapes = {
      {"ema_left", "elevator_l", {5000, 5000, 5000, 5000, 5000, 5000, 5000, 5000, 5000}, phm_ROLE_MONITORED},
      {"e", "", {16, 16, 16, 0, 0, 0, 0, 0, 0}, phm_ROLE_OPPOSING},
      {std::string(64, 'x'), std::string(64, 's'), {1, 2, 3, 4, 5, 6, 7, 8, 9}, phm_ROLE_MONITORED},
      {"odd", "s", {3, 0, 1, 0, 2, 0, 5, 0, 7}, phm_ROLE_MONITORED},
      {"none", "s", {0, 0, 0, 0, 0, 0, 0, 0, 0}, phm_ROLE_MONITORED},
  };
  dds::SerializedSamples taken(8);
  dds::SampleBuffers<phm_PhaseCurrentWindow> decoded(1);
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const Shape& sh = shapes[k];
    std::vector<float> ch[9];
    phm_PhaseCurrentWindow s{};
    ASSERT_TRUE(idl::set_string(s.actuator_id, sh.actuator));
    ASSERT_TRUE(idl::set_string(s.surface_id, sh.surface));
    s.test_id = 0x0102030405060708ull + k;
    s.flight_hours = 1234.5 + static_cast<double>(k);
    s.sample_rate_hz = 10000.0 / 3.0;
    s.role = sh.role;
    const auto seqs = idl::window_sequences(s);
    for (int c = 0; c < 9; ++c) {
      ch[c] = channel(static_cast<std::size_t>(c), sh.lengths[c]);
      idl::borrow_sequence(*seqs[c], ch[c]);
    }
    writer.write(s);
    ASSERT_EQ(taken.take(reader), 1u) << "shape " << k;  // local delivery: the sample is there on return
    ASSERT_TRUE(taken.valid(0));
    const std::span<const std::byte> bytes = taken.bytes(0);
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ(bytes[1], (repr == DDS_DATA_REPRESENTATION_XCDR1 ? std::byte{0x01} : std::byte{0x07}))
        << "the encoding asked for";

    // In place: what was written, and what Cyclone's deserialiser gives from the same bytes.
    const std::optional<CdrWindow> got = read_window_cdr(bytes);
    ASSERT_TRUE(got.has_value()) << "shape " << k;
    WindowView want;
    want.actuator_id = sh.actuator;
    want.test_id = s.test_id;
    want.flight_hours = s.flight_hours;
    want.sample_rate_hz = s.sample_rate_hz;
    const auto w = want.channels();
    for (int c = 0; c < 9; ++c) *w[c] = ch[c];
    expect_same(*got, want, sh.surface, static_cast<uint32_t>(sh.role));
    for (std::span<const float> c : {got->view.i_a, got->view.ihat_c}) {
      if (c.empty()) continue;
      EXPECT_GE(static_cast<const void*>(c.data()), static_cast<const void*>(bytes.data())) << "not in place";
      EXPECT_LE(static_cast<const void*>(c.data() + c.size()), static_cast<const void*>(bytes.data() + bytes.size()));
    }
    ASSERT_TRUE(taken.deserialize(0, decoded, 0));
    const phm_PhaseCurrentWindow& d = decoded.sample(0);
    WindowView dv;
    dv.actuator_id = std::string_view(d.actuator_id);
    dv.test_id = d.test_id;
    dv.flight_hours = d.flight_hours;
    dv.sample_rate_hz = d.sample_rate_hz;
    const auto dq = idl::window_sequences(d);
    const auto dvs = dv.channels();
    for (int c = 0; c < 9; ++c) *dvs[c] = idl::view(*dq[c]);
    expect_same(*got, dv, std::string_view(d.surface_id), static_cast<uint32_t>(d.role));

    // Damaged copies (kept 8-aligned like Cyclone's buffer, the header at 4 mod 8 as there).
    const std::size_t n = bytes.size();
    std::vector<std::uint64_t> store(n / 8 + 2);
    std::byte* copy = reinterpret_cast<std::byte*>(store.data()) + 4;
    auto with = [&](auto&& damage) {
      std::memcpy(copy, bytes.data(), n);
      return damage(std::span<std::byte>(copy, n));
    };
    EXPECT_TRUE(with([](std::span<std::byte> b) { return read_window_cdr(b).has_value(); })) << "the copy itself";
    // A strict prefix lacks at least the role: refused. Every length of a small window; of the large
    // one the first and last 512 and every 97th between (the libFuzzer target reads exact-size
    // buffers under ASan).
    for (std::size_t len = 0; len < n; ++len) {
      if (n > 4096 && len > 512 && len + 512 < n && len % 97 != 0) continue;
      EXPECT_FALSE(read_window_cdr(bytes.first(len)).has_value()) << "prefix " << len;
    }
    auto u32_at = [&](std::span<std::byte> b, std::size_t off, std::uint32_t v) { std::memcpy(b.data() + off, &v, 4); };
    const std::size_t id_len_at = 4;  // the actuator id's length follows the header
    // Other encodings: big-endian CDR, PL_CDR, XCDR2 delimited, unknown.
    for (std::byte id :
         {std::byte{0x00}, std::byte{0x02}, std::byte{0x03}, std::byte{0x06}, std::byte{0x09}, std::byte{0xff}}) {
      EXPECT_FALSE(with([&](std::span<std::byte> b) {
        b[1] = id;
        return read_window_cdr(b).has_value();
      })) << "identifier "
          << static_cast<int>(id);
    }
    EXPECT_FALSE(with([&](std::span<std::byte> b) {
      b[0] = std::byte{0x01};
      return read_window_cdr(b).has_value();
    }));
    // The actuator id: empty (no NUL), beyond its bound, longer than the data, not terminated.
    for (std::uint32_t bad : {0u, 66u, 1000u, 0xffffffffu}) {
      EXPECT_FALSE(with([&](std::span<std::byte> b) {
        u32_at(b, id_len_at, bad);
        return read_window_cdr(b).has_value();
      })) << "id length "
          << bad;
    }
    EXPECT_FALSE(with([&](std::span<std::byte> b) {
      b[id_len_at + 4 + sh.actuator.size()] = std::byte{'!'};  // the NUL
      return read_window_cdr(b).has_value();
    }));
    // A channel's count beyond what is left (i_a's count follows the id, the test id and two doubles).
    const std::size_t data_at = 4;
    std::size_t pos = 4 + sh.actuator.size() + 1;  // from the start of the data
    const std::size_t a8 = repr == DDS_DATA_REPRESENTATION_XCDR1 ? 8 : 4;
    pos = (pos + a8 - 1) / a8 * a8 + 8;  // test id
    pos = (pos + a8 - 1) / a8 * a8 + 8;  // flight hours
    pos = (pos + a8 - 1) / a8 * a8 + 8;  // sample rate
    pos = (pos + 3) / 4 * 4;             // i_a's count
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + data_at + pos, 4);
    ASSERT_EQ(count, sh.lengths[0]) << "the layout the test expects";
    for (std::uint32_t bad : {static_cast<std::uint32_t>(n), 0x40000000u, 0xffffffffu}) {
      EXPECT_FALSE(with([&](std::span<std::byte> b) {
        u32_at(b, data_at + pos, bad);
        return read_window_cdr(b).has_value();
      })) << "count "
          << bad;
    }
    // Trailing bytes beyond padding: not this type.
    std::vector<std::uint64_t> longer_store((n + 8) / 8 + 2);
    std::byte* longer = reinterpret_cast<std::byte*>(longer_store.data()) + 4;
    std::memcpy(longer, bytes.data(), n);
    EXPECT_TRUE(read_window_cdr(std::span<const std::byte>(longer, n + 3)).has_value()) << "3 bytes of padding";
    EXPECT_FALSE(read_window_cdr(std::span<const std::byte>(longer, n + 4)).has_value());
    // Misaligned: a float channel that cannot be read in place is refused, not read unaligned.
    if (sh.lengths[0] > 0) {
      std::vector<std::byte> odd(n + 1);
      std::memcpy(odd.data() + 1, bytes.data(), n);
      const bool aligned = reinterpret_cast<std::uintptr_t>(odd.data() + 1) % alignof(float) == 0;
      if (!aligned) {
        EXPECT_FALSE(read_window_cdr(std::span<const std::byte>(odd.data() + 1, n)).has_value());
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Encodings, WindowCdr,
                         ::testing::Values(DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2),
                         [](const auto& info) {
                           return info.param == DDS_DATA_REPRESENTATION_XCDR1 ? "Xcdr1" : "Xcdr2";
                         });

}  // namespace
}  // namespace phm::feature
