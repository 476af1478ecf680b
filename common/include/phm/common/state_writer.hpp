// state_writer.hpp: the "record" half of publish-then-record, on a thread of its own.
//
// A processing service publishes its outputs and then records their consequences (its state and the
// processed test ids) in the StateStore. Done on the loop thread, every commit of SQLite's WAL mode is
// cheap, but every few hundred kB of WAL a commit also checkpoints: fdatasync of the WAL, the pages
// copied into the database, fdatasync of the database. Measured in phm-prognostics at 100 windows/s
// (strace -T): about once a second, 8-55 ms of fdatasync on the loop thread, which was the tail of
// the RUL latency (docs/performance.md, "Pipeline").
//
// StateWriter does the recording on its own thread and its own database connection, so the loop only
// hands over a batch's consequences:
//  - a value per (namespace, key) as a function run on the writer thread (the service copies its
//    state and serialises the copy there); a newer value of a key replaces a pending older one;
//  - the processed (namespace, actuator, test id) marks of the batch.
// Each commit() of the loop is a consistent cut (the state after that batch), and the writer commits
// what is pending in one transaction, so the store always holds the state after some batch, never a
// mix. What is handed over but not yet committed is lost by a SIGKILL, exactly like the state of a
// batch that was published but not yet recorded before: the transient-local replay re-delivers the
// inputs after the restart and the service republishes the same outputs (the next service drops the
// repeats by test id). So the uncommitted marks are bounded (max_pending_marks, back-pressure on the
// loop) well below the replay depth of the input topics (topics.hpp). pending_processed() tells the
// loop about marks that are handed over but not yet readable from the store.
//
// Group commit: a transaction begins at most once per commit_interval (20 ms by default); the batches
// handed over meanwhile wait and share it. Every SQLite transaction in WAL mode takes and releases its
// locks (fcntl) and appends the pages it changed; a service at thousands of windows per second handed
// over a batch, and committed a transaction, every millisecond or so (docs/history/performance-pipeline.md, "Ninth
// pass"). The wait ends at once for flush(), for the destructor, and when the marks in flight reach
// half of max_pending_marks, so that the loop is not held back by the interval.
#pragma once

#include "phm/common/state_store.hpp"
#include "phm/common/topics.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace phm::state {

class StateWriter {
 public:
  using Value = std::function<std::string()>;  // run on the writer thread

  // The processed marks kept per (namespace, actuator): the newest by test id. The transient-local
  // replay redelivers at most an actuator's newest kReplayDepth samples, so an older mark is never
  // asked for again; twice that is kept for margin. An actuator's older marks are deleted in the
  // transaction of every kPruneEvery-th mark of it (and of its first after the start), so its marks
  // stay below kKeptMarks + kPruneEvery.
  static constexpr std::size_t kKeptMarks = 2 * static_cast<std::size_t>(dds::qos::kReplayDepth);
  static constexpr std::size_t kPruneEvery = 64;

  // One loop batch's consequences.
  struct Batch {
    std::map<std::pair<std::string, std::string>, Value> puts;          // (namespace, key) -> value
    std::vector<std::tuple<std::string, std::string, uint64_t>> marks;  // (namespace, actuator, test id)
    void put(std::string ns, std::string key, Value v) { puts[{std::move(ns), std::move(key)}] = std::move(v); }
    void mark_processed(std::string ns, std::string actuator, uint64_t test_id) {
      marks.emplace_back(std::move(ns), std::move(actuator), test_id);
    }
    bool empty() const { return puts.empty() && marks.empty(); }
  };

  // Opens its own connection to `file` (WAL mode: the loop's connection keeps reading meanwhile).
  static constexpr std::chrono::milliseconds kDefaultCommitInterval{20};
  explicit StateWriter(const std::filesystem::path& file, std::size_t max_pending_marks = 256,
                       std::chrono::milliseconds commit_interval = kDefaultCommitInterval)
      : store_(file),
        max_pending_marks_(max_pending_marks),
        commit_interval_(commit_interval),
        thread_([this] { loop(); }) {}

  // Commits what is pending, then stops. A failure there cannot be reported any more; the state is
  // then recovered from the replay, as after a crash.
  ~StateWriter() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  StateWriter(const StateWriter&) = delete;
  StateWriter& operator=(const StateWriter&) = delete;

  // Hands a batch to the writer thread. Blocks while more than max_pending_marks marks are not yet
  // committed (the disk is slower than the input). Rethrows a failure of the writer thread.
  void commit(Batch batch) {
    if (batch.empty()) return;
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return failure_ || in_flight_.size() < max_pending_marks_; });
    if (failure_) std::rethrow_exception(failure_);
    for (auto& [key, value] : batch.puts) pending_.puts[key] = std::move(value);
    for (auto& m : batch.marks) {
      in_flight_.insert(m);
      pending_.marks.push_back(std::move(m));
    }
    ++handed_;
    wake_.notify_one();
  }

  // A mark handed over and not yet committed (so not yet visible to a read of the store).
  bool pending_processed(const std::string& ns, const std::string& actuator, uint64_t test_id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return in_flight_.count({ns, actuator, test_id}) > 0;
  }

  // Blocks until everything handed over is committed; rethrows a failure of the writer thread.
  void flush() {
    std::unique_lock<std::mutex> lock(mutex_);
    const uint64_t target = handed_;
    ++flushing_;
    wake_.notify_one();
    done_.wait(lock, [&] { return failure_ || committed_ >= target; });
    --flushing_;
    if (failure_) std::rethrow_exception(failure_);
  }

  // Transactions committed so far (several handed batches can share one).
  uint64_t transactions() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return transactions_;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || (!failure_ && !pending_.empty()); });
      if (failure_ || pending_.empty()) {
        if (stop_) return;
        continue;
      }
      // Group commit (above): more batches may join until commit_interval after the last began.
      wake_.wait_until(lock, last_begin_ + commit_interval_,
                       [this] { return stop_ || flushing_ > 0 || 2 * in_flight_.size() >= max_pending_marks_; });
      last_begin_ = std::chrono::steady_clock::now();
      Batch work = std::move(pending_);
      pending_ = Batch{};
      const uint64_t upto = handed_;
      lock.unlock();
      std::exception_ptr failure;
      try {
        std::vector<std::pair<const std::pair<std::string, std::string>*, std::string>> values;
        values.reserve(work.puts.size());
        for (const auto& [key, value] : work.puts) values.emplace_back(&key, value());
        store_.transaction([&] {
          for (const auto& [key, value] : values) store_.put(key->first, key->second, value);
          for (const auto& [ns, actuator, test_id] : work.marks) store_.mark_processed(ns, actuator, test_id);
          for (const auto& [ns, actuator, test_id] : work.marks) {
            std::size_t& since = marks_since_prune_.try_emplace({ns, actuator}, kPruneEvery).first->second;
            if (++since >= kPruneEvery) {
              store_.prune_processed(ns, actuator, kKeptMarks);
              since = 0;
            }
          }
        });
      } catch (...) {
        failure = std::current_exception();
      }
      lock.lock();
      if (failure) {
        failure_ = failure;
      } else {
        for (const auto& m : work.marks) in_flight_.erase(m);
        committed_ = upto;
        ++transactions_;
      }
      done_.notify_all();
    }
  }

  StateStore store_;                                                              // used by the writer thread only
  std::map<std::pair<std::string, std::string>, std::size_t> marks_since_prune_;  // writer thread only
  const std::size_t max_pending_marks_;
  const std::chrono::milliseconds commit_interval_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;  // the writer: work or stop
  std::condition_variable done_;  // the loop: a transaction committed (or failed)
  Batch pending_;
  std::set<std::tuple<std::string, std::string, uint64_t>> in_flight_;
  uint64_t handed_ = 0;
  uint64_t committed_ = 0;
  uint64_t transactions_ = 0;
  int flushing_ = 0;                                    // flush() calls waiting
  std::chrono::steady_clock::time_point last_begin_{};  // of the last transaction
  std::exception_ptr failure_;
  bool stop_ = false;
  std::thread thread_;  // last: started after every other member exists
};

}  // namespace phm::state
