// dds.hpp: a thin, move-only RAII layer over the Cyclone DDS C API (dds/dds.h).
//
// cyclonedds-cxx is not packaged for Debian 12, so this header gives the services what they need of
// it and nothing more: Participant, Topic<T>, Writer<T>, Reader<T>, WaitSet, GuardCondition,
// ReadCondition and Qos. Every C return code goes through check(), which turns a negative code into
// a DdsError carrying the code and dds_strretcode() text. Destructors never throw; an entity owns
// its handle exclusively (no shared ownership, no global registry) and deleting a parent in Cyclone
// deletes its children, so members must be declared parent-first to be destroyed child-first.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace phm::dds {

// An infrastructure failure reported by Cyclone.
class DdsError : public std::runtime_error {
 public:
  DdsError(dds_return_t code, const std::string& what)
      : std::runtime_error(what + ": " + dds_strretcode(code) + " (" + std::to_string(code) + ")"), code_(code) {}
  dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

// The one choke point for Cyclone return codes: negative means failure.
inline dds_return_t check(dds_return_t rc, const char* what) {
  if (rc < 0) throw DdsError(rc, what);
  return rc;
}

inline dds_duration_t to_duration(std::chrono::nanoseconds d) { return static_cast<dds_duration_t>(d.count()); }

// Owns one dds_entity_t. Move-only; the destructor deletes the entity (and with it its children).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  ~Entity() { reset(); }

  dds_entity_t handle() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  void reset() noexcept {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Owns a dds_qos_t. Setters return *this so profiles read as one expression.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  Qos(const Qos& other) : qos_(dds_create_qos()) { dds_copy_qos(qos_, other.qos_); }
  Qos& operator=(const Qos& other) {
    if (this != &other) dds_copy_qos(qos_, other.qos_);
    return *this;
  }
  Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
  Qos& operator=(Qos&& other) noexcept {
    std::swap(qos_, other.qos_);
    return *this;
  }
  ~Qos() {
    if (qos_ != nullptr) dds_delete_qos(qos_);
  }

  Qos& reliable(std::chrono::milliseconds max_blocking = std::chrono::milliseconds(1000)) {
    dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, to_duration(max_blocking));
    return *this;
  }
  Qos& best_effort() {
    dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
    return *this;
  }
  Qos& volatile_durability() {
    dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
    return *this;
  }
  Qos& transient_local() {
    dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
    return *this;
  }
  Qos& keep_last(int32_t depth) {
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
    return *this;
  }
  Qos& keep_all() {
    dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    return *this;
  }
  // What a transient-local writer replays to a late joiner, per instance (see docs/topics.md).
  Qos& durability_service_keep_last(int32_t depth) {
    dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
    return *this;
  }
  Qos& resource_limits(int32_t max_samples, int32_t max_instances, int32_t max_per_instance) {
    dds_qset_resource_limits(qos_, max_samples, max_instances, max_per_instance);
    return *this;
  }
  Qos& liveliness_automatic(std::chrono::milliseconds lease) {
    dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, to_duration(lease));
    return *this;
  }
  Qos& destination_order_by_source() {
    dds_qset_destination_order(qos_, DDS_DESTINATIONORDER_BY_SOURCE_TIMESTAMP);
    return *this;
  }
  Qos& autodispose(bool on) {
    dds_qset_writer_data_lifecycle(qos_, on);
    return *this;
  }

  // Cyclone extension: no matching with the readers and writers of the same participant.
  Qos& ignore_local_participant() {
    dds_qset_ignorelocal(qos_, DDS_IGNORELOCAL_PARTICIPANT);
    return *this;
  }

  const dds_qos_t* get() const noexcept { return qos_; }

 private:
  dds_qos_t* qos_;
};

// A domain participant. When `config` is not empty, the domain is first created explicitly with
// that Cyclone configuration (a file:// URI or XML), which overrides CYCLONEDDS_URI for this process.
class Participant {
 public:
  explicit Participant(dds_domainid_t domain, const std::string& config = {}) {
    if (!config.empty()) {
      const dds_entity_t d = dds_create_domain(domain, config.c_str());
      // PRECONDITION_NOT_MET: this process already created the domain (several participants in
      // one process, as in unit tests); the existing domain and its configuration are used.
      if (d != DDS_RETCODE_PRECONDITION_NOT_MET) domain_ = Entity(check(d, "dds_create_domain"));
    }
    entity_ = Entity(check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant"));
  }
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity domain_;  // declared first: destroyed last
  Entity entity_;
};

// Compile-time binding between an idlc-generated C type and its topic: name, descriptor and the
// named QoS profile of the topic. Specialised in topics.hpp.
template <typename T>
struct TopicTraits;

template <typename T>
class Topic {
 public:
  explicit Topic(const Participant& participant)
      : entity_(check(dds_create_topic(participant.handle(), TopicTraits<T>::descriptor(), TopicTraits<T>::kName,
                                       TopicTraits<T>::qos().get(), nullptr),
                      "dds_create_topic")) {}
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity entity_;
};

template <typename T>
class Writer {
 public:
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos = TopicTraits<T>::writer_qos())
      : entity_(
            check(dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr), "dds_create_writer")) {}
  // Writes and sends. With Cyclone's Internal/WriteBatch on (service_dds_config, CommonOptions::
  // write_batch) a write only queues its message, so write() sends what is queued at once.
  void write(const T& sample) {
    check(dds_write(entity_.handle(), &sample), "dds_write");
    dds_write_flush(entity_.handle());
  }
  // Writes without sending where WriteBatch is on: the messages of several writes go out together,
  // in as few datagrams as fit, at flush(). Without WriteBatch it is write() (Cyclone sends at once).
  void write_queued(const T& sample) { check(dds_write(entity_.handle(), &sample), "dds_write"); }
  void flush() { dds_write_flush(entity_.handle()); }
  // Number of matched readers right now.
  uint32_t matched_readers() const {
    dds_publication_matched_status_t st{};
    check(dds_get_publication_matched_status(entity_.handle(), &st), "dds_get_publication_matched_status");
    return st.current_count;
  }
  // Readers matched since the writer was created (a restarted reader counts again, while the dead
  // one still counts in matched_readers() until its lease expires).
  uint32_t matched_readers_total() const {
    dds_publication_matched_status_t st{};
    check(dds_get_publication_matched_status(entity_.handle(), &st), "dds_get_publication_matched_status");
    return st.total_count;
  }
  // Blocks until every matched reliable reader acknowledged what was written, or the timeout.
  bool wait_for_acks(std::chrono::milliseconds timeout) {
    const dds_return_t rc = dds_wait_for_acks(entity_.handle(), to_duration(timeout));
    if (rc == DDS_RETCODE_TIMEOUT) return false;
    check(rc, "dds_wait_for_acks");
    return true;
  }
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity entity_;
};

// A sample taken from a reader; the loan is returned when the batch is destroyed.
template <typename T>
class LoanedSamples {
 public:
  LoanedSamples(dds_entity_t reader, std::size_t max) : reader_(reader), ptrs_(max, nullptr), infos_(max) {}
  LoanedSamples(const LoanedSamples&) = delete;
  LoanedSamples& operator=(const LoanedSamples&) = delete;
  LoanedSamples(LoanedSamples&& o) noexcept
      : reader_(o.reader_),
        ptrs_(std::move(o.ptrs_)),
        infos_(std::move(o.infos_)),
        count_(std::exchange(o.count_, 0)) {}
  ~LoanedSamples() {
    if (count_ > 0) (void)dds_return_loan(reader_, ptrs_.data(), static_cast<int32_t>(count_));
  }
  std::size_t size() const noexcept { return count_; }
  const T& sample(std::size_t i) const { return *static_cast<const T*>(ptrs_[i]); }
  const dds_sample_info_t& info(std::size_t i) const { return infos_[i]; }
  bool valid(std::size_t i) const { return infos_[i].valid_data; }

  void** ptrs() { return ptrs_.data(); }
  dds_sample_info_t* infos() { return infos_.data(); }
  void set_count(std::size_t n) { count_ = n; }

 private:
  dds_entity_t reader_;
  std::vector<void*> ptrs_;
  std::vector<dds_sample_info_t> infos_;
  std::size_t count_ = 0;
};

// Samples owned by the caller that serialised samples are deserialised into (SerializedSamples::
// deserialize, dds_serialized.hpp) and that are kept from one take to the next: Cyclone reuses a
// sequence's buffer when it is large enough for the received length, so a stream of same-sized
// samples is deserialised without allocating (a loan allocates and frees every sequence of every
// sample). release_if() frees the contents of samples the caller
// does not want to keep (an oversized input must not stay allocated).
template <typename T>
class SampleBuffers {
 public:
  explicit SampleBuffers(std::size_t count) : samples_(count), ptrs_(count) {
    for (std::size_t i = 0; i < count; ++i) ptrs_[i] = &samples_[i];
  }
  SampleBuffers(const SampleBuffers&) = delete;
  SampleBuffers& operator=(const SampleBuffers&) = delete;
  ~SampleBuffers() {
    for (T& s : samples_) dds_sample_free(&s, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
  }
  std::size_t capacity() const noexcept { return samples_.size(); }
  const T& sample(std::size_t i) const { return samples_[i]; }
  template <typename Pred>
  void release_if(Pred pred) {
    for (T& s : samples_) {
      if (pred(static_cast<const T&>(s))) {
        dds_sample_free(&s, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
        s = T{};
      }
    }
  }

  void** ptrs() { return ptrs_.data(); }

 private:
  std::vector<T> samples_;  // value-initialised: empty sequences, nothing to free
  std::vector<void*> ptrs_;
};

template <typename T>
class Reader {
 public:
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos = TopicTraits<T>::reader_qos())
      : entity_(
            check(dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr), "dds_create_reader")) {}

  // Takes up to `max` samples (data and instance-state changes) on loan.
  LoanedSamples<T> take(std::size_t max = 64) {
    LoanedSamples<T> batch(entity_.handle(), max);
    const dds_return_t n = check(dds_take(entity_.handle(), batch.ptrs(), batch.infos(), max,
                                          static_cast<uint32_t>(max)),
                                 "dds_take");
    batch.set_count(static_cast<std::size_t>(n));
    return batch;
  }
  // Calls fn(sample, info) for every valid sample currently available; returns how many.
  std::size_t take_each(const std::function<void(const T&, const dds_sample_info_t&)>& fn, std::size_t batch = 64) {
    std::size_t total = 0;
    for (;;) {
      LoanedSamples<T> s = take(batch);
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.valid(i)) {
          fn(s.sample(i), s.info(i));
          ++total;
        }
      }
      if (s.size() < batch) return total;
    }
  }
  // Takes one batch of up to `batch` samples and calls fn for each valid one; returns how many were
  // taken. A service's loop handler takes one batch per wake-up, so that under a sustained stream the
  // loop still gets to its heartbeat and watchdog between batches (the read condition stays triggered).
  std::size_t take_batch(const std::function<void(const T&, const dds_sample_info_t&)>& fn, std::size_t batch = 64) {
    LoanedSamples<T> s = take(batch);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.valid(i)) fn(s.sample(i), s.info(i));
    }
    return s.size();
  }
  uint32_t matched_writers() const {
    dds_subscription_matched_status_t st{};
    check(dds_get_subscription_matched_status(entity_.handle(), &st), "dds_get_subscription_matched_status");
    return st.current_count;
  }
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity entity_;
};

// A condition that another thread sets, e.g. to wake the main loop for shutdown.
class GuardCondition {
 public:
  explicit GuardCondition(const Participant& participant)
      : entity_(check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}
  void set(bool triggered = true) {
    check(dds_set_guardcondition(entity_.handle(), triggered), "dds_set_guardcondition");
  }
  bool triggered() const {
    bool t = false;
    check(dds_read_guardcondition(entity_.handle(), &t), "dds_read_guardcondition");
    return t;
  }
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity entity_;
};

// Triggers when the reader has any sample not yet taken.
class ReadCondition {
 public:
  template <typename T>
  explicit ReadCondition(const Reader<T>& reader)
      : entity_(check(dds_create_readcondition(reader.handle(), DDS_ANY_STATE), "dds_create_readcondition")) {}
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity entity_;
};

// A waitset; attach conditions with an integer tag, wait returns the tags that fired.
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant)
      : entity_(check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}
  void attach(dds_entity_t condition, dds_attach_t tag) {
    check(dds_waitset_attach(entity_.handle(), condition, tag), "dds_waitset_attach");
  }
  void detach(dds_entity_t condition) { check(dds_waitset_detach(entity_.handle(), condition), "dds_waitset_detach"); }
  // Returns the tags of the triggered conditions; empty on timeout.
  std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout) {
    std::vector<dds_attach_t> fired(16);
    const dds_return_t n = check(dds_waitset_wait(entity_.handle(), fired.data(), fired.size(), to_duration(timeout)),
                                 "dds_waitset_wait");
    fired.resize(std::min<std::size_t>(static_cast<std::size_t>(n), fired.size()));
    return fired;
  }
  dds_entity_t handle() const noexcept { return entity_.handle(); }

 private:
  Entity entity_;
};

// A topic with one writer on it: what a service publishes.
template <typename T>
class Publisher {
 public:
  explicit Publisher(const Participant& participant, const Qos& qos = TopicTraits<T>::writer_qos())
      : topic_(participant), writer_(participant, topic_, qos) {}
  void write(const T& sample) { writer_.write(sample); }
  void write_queued(const T& sample) { writer_.write_queued(sample); }
  void flush() { writer_.flush(); }
  Writer<T>& writer() { return writer_; }

 private:
  Topic<T> topic_;  // parent first: destroyed after the writer
  Writer<T> writer_;
};

// A topic with one reader and its read condition: what a service subscribes to.
template <typename T>
class Subscription {
 public:
  explicit Subscription(const Participant& participant, const Qos& qos = TopicTraits<T>::reader_qos())
      : topic_(participant), reader_(participant, topic_, qos), condition_(reader_) {}
  Reader<T>& reader() { return reader_; }
  dds_entity_t condition() const { return condition_.handle(); }

 private:
  Topic<T> topic_;
  Reader<T> reader_;
  ReadCondition condition_;
};

}  // namespace phm::dds
