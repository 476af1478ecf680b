// dds_serialized.hpp: samples taken in their serialised form (dds_takecdr), referenced, not copied.
//
// For a reader that can use the CDR of a sample in place (phm-feature's windows, window_cdr.hpp):
// Cyclone keeps a received sample as its serialised form, which it has checked against the type and
// put in this host's byte order on reception, and dds_take would copy it out into a C sample. Here the
// caller gets the bytes themselves, held by a reference until clear(). A sample the caller cannot read
// in place is deserialised into a caller's SampleBuffers slot as dds_take would (deserialize()).
#pragma once

#include "phm/common/dds.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <cstddef>
#include <span>
#include <vector>

namespace phm::dds {

class SerializedSamples {
 public:
  explicit SerializedSamples(std::size_t capacity)
      : serdata_(capacity), infos_(capacity), refs_(capacity), held_(capacity, nullptr) {}
  SerializedSamples(const SerializedSamples&) = delete;
  SerializedSamples& operator=(const SerializedSamples&) = delete;
  ~SerializedSamples() { clear(); }

  std::size_t capacity() const noexcept { return serdata_.size(); }
  std::size_t size() const noexcept { return count_; }
  const dds_sample_info_t& info(std::size_t i) const { return infos_[i]; }
  bool valid(std::size_t i) const { return infos_[i].valid_data; }
  // The CDR of sample i, its 4-byte encapsulation header first; valid until clear().
  std::span<const std::byte> bytes(std::size_t i) const {
    return {static_cast<const std::byte*>(refs_[i].iov_base), static_cast<std::size_t>(refs_[i].iov_len)};
  }
  // Deserialises sample i into slot `slot` of `into` (reusing its buffers, as dds_take does).
  template <typename T>
  bool deserialize(std::size_t i, SampleBuffers<T>& into, std::size_t slot) const {
    return ddsi_serdata_to_sample(serdata_[i], into.ptrs()[slot], nullptr, nullptr);
  }

  // Releases the samples of the last take.
  void clear() noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      if (held_[i] != nullptr) ddsi_serdata_to_ser_unref(held_[i], &refs_[i]);
      held_[i] = nullptr;
      ddsi_serdata_unref(serdata_[i]);
    }
    count_ = 0;
  }

  // Takes up to capacity() samples of `reader` (after releasing the last take's); returns how many.
  template <typename T>
  std::size_t take(const Reader<T>& reader) {
    clear();
    const auto max = static_cast<uint32_t>(capacity());
    const dds_return_t n = check(dds_takecdr(reader.handle(), serdata_.data(), max, infos_.data(), DDS_ANY_STATE),
                                 "dds_takecdr");
    count_ = static_cast<std::size_t>(n);
    for (std::size_t i = 0; i < count_; ++i) {
      refs_[i] = ddsrt_iovec_t{};
      if (!infos_[i].valid_data) continue;  // an instance-state change: no data
      const uint32_t size = ddsi_serdata_size(serdata_[i]);
      held_[i] = ddsi_serdata_to_ser_ref(serdata_[i], 0, size, &refs_[i]);
      if (held_[i] == nullptr) refs_[i] = ddsrt_iovec_t{};  // no bytes: the caller deserialises instead
    }
    return count_;
  }

 private:
  std::vector<ddsi_serdata*> serdata_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<ddsrt_iovec_t> refs_;
  std::vector<ddsi_serdata*> held_;  // what to_ser_ref returned, for to_ser_unref
  std::size_t count_ = 0;
};

}  // namespace phm::dds
