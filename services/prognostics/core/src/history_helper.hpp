// HistoryHelper: the thread that runs the model chain and produces variates for Prognoser::initialize
// (prognoser_history.cpp), one job at a time (internal header).
//
// A job that throws does not end the process: the exception is kept, failed() turns true at once (the
// caller stops its own half and does not wait for work the helper will not do), and finish() hands the
// exception to the caller, which rethrows it on its own thread, as the serial pass would have thrown. The
// helper then takes the next job.
//
// One per process (instance(), started on first use and kept with its variate chunks, so that a first
// estimate pays neither a thread's creation nor page faults). Callers share it safely: a caller that finds
// it reserved by another runs its pass alone, with the same result bit for bit
// (tests/prognostics/history_threads_test.cpp, TwoCallersAtOnceBothGetTheSerialResult).
#pragma once

#include "variate_stream.hpp"

#include <pthread.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>

namespace phm::prognostics::detail {

class HistoryHelper {
 public:
  // chunks_ahead: the variate chunks its stream keeps produced and unread.
  explicit HistoryHelper(std::size_t chunks_ahead) : stream_(chunks_ahead), thread_([this] { run(); }) {}
  HistoryHelper(const HistoryHelper&) = delete;
  HistoryHelper& operator=(const HistoryHelper&) = delete;
  ~HistoryHelper() {
    {
      const std::lock_guard<std::mutex> lock(mu_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  // The process's helper.
  static HistoryHelper& instance();

  // Reserves the helper and its stream for one job; false if another caller has them.
  bool try_reserve() {
    const std::lock_guard<std::mutex> lock(mu_);
    if (reserved_ || stopping_) return false;
    reserved_ = true;
    failed_.store(false, std::memory_order_relaxed);
    error_ = nullptr;
    return true;
  }
  [[nodiscard]] VariateStream& stream() noexcept { return stream_; }
  // Runs fn(ctx) on the helper thread (reserved first).
  void start(void (*fn)(void*), void* ctx) {
    {
      const std::lock_guard<std::mutex> lock(mu_);
      fn_ = fn;
      ctx_ = ctx;
    }
    wake_.notify_one();
  }
  // True as soon as the running job has thrown.
  [[nodiscard]] bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  // Waits for the job to return, releases the reservation and returns what the job threw (null if
  // nothing).
  std::exception_ptr finish() {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [this] { return fn_ == nullptr && !running_; });
    reserved_ = false;
    std::exception_ptr e = error_;
    error_ = nullptr;
    return e;
  }

 private:
  void run() {
    pthread_setname_np(pthread_self(), "phm-history");
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      wake_.wait(lock, [this] { return stopping_ || fn_ != nullptr; });
      if (stopping_) return;
      void (*fn)(void*) = fn_;
      void* ctx = ctx_;
      fn_ = nullptr;
      running_ = true;
      lock.unlock();
      std::exception_ptr error;
      try {
        fn(ctx);
      } catch (...) {  // on this thread it would be std::terminate: the caller gets it from finish()
        error = std::current_exception();
        failed_.store(true, std::memory_order_release);
      }
      lock.lock();
      error_ = error;
      running_ = false;
      done_.notify_all();
    }
  }

  std::mutex mu_;  // owns everything below but the stream, failed_ and thread_
  std::condition_variable wake_;
  std::condition_variable done_;
  void (*fn_)(void*) = nullptr;
  void* ctx_ = nullptr;
  bool reserved_ = false;
  bool running_ = false;
  bool stopping_ = false;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
  VariateStream stream_;
  std::thread thread_;  // last: starts once everything above exists
};

}  // namespace phm::prognostics::detail
