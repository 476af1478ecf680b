// worker_pool.hpp: a fixed set of threads that run the iterations of one loop in parallel.
//
// run(count, fn) calls fn(i) exactly once for every i in [0, count), on the calling thread and the
// pool's threads, and returns when all calls have returned; calls of one run() may run in any order
// and at the same time, so fn writes its result into slot i and the caller consumes the slots in
// order afterwards (phm-feature: features of a batch of windows in parallel, published in the
// batch's order). An exception thrown by fn is rethrown by run() after all calls have finished
// (the first one, when several throw). run() is called from one thread at a time.
//
// The threads are created in the constructor: create the pool after ShutdownSignals, so that they
// inherit its blocked signal mask.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace phm::feature {

class WorkerPool {
 public:
  // threads: how many calls run at once, the calling thread included (1: everything on the caller).
  explicit WorkerPool(std::size_t threads) {
    for (std::size_t t = 1; t < threads; ++t) workers_.emplace_back([this] { loop(); });
  }
  ~WorkerPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  std::size_t threads() const noexcept { return workers_.size() + 1; }

  void run(std::size_t count, const std::function<void(std::size_t)>& fn) {
    if (count == 0) return;
    if (workers_.empty() || count == 1) {
      for (std::size_t i = 0; i < count; ++i) fn(i);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      fn_ = &fn;
      count_ = count;
      next_.store(0);
      done_ = 0;
      error_ = nullptr;
      ++generation_;
    }
    wake_.notify_all();
    work();
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return done_ == count_ && active_ == 0; });
    fn_ = nullptr;
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  // Takes iterations until none is left. A thread inside work() is counted in active_, and run()
  // returns only when no thread is inside, so no thread can take an index of the next run() with
  // the function of this one.
  void work() {
    const std::function<void(std::size_t)>* fn = nullptr;
    std::size_t count = 0;
    {
      std::lock_guard lock(mutex_);
      if (fn_ == nullptr) return;
      fn = fn_;
      count = count_;
      ++active_;
    }
    std::size_t ran = 0;
    std::exception_ptr error;
    for (std::size_t i = next_.fetch_add(1); i < count; i = next_.fetch_add(1)) {
      try {
        (*fn)(i);
      } catch (...) {
        if (!error) error = std::current_exception();
      }
      ++ran;
    }
    std::lock_guard lock(mutex_);
    if (error && !error_) error_ = error;
    done_ += ran;
    --active_;
    if (done_ == count_ && active_ == 0) finished_.notify_all();
  }

  void loop() {
    std::size_t seen = 0;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || (generation_ != seen && fn_ != nullptr); });
        if (stop_) return;
        seen = generation_;
      }
      work();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  const std::function<void(std::size_t)>* fn_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::size_t done_ = 0;
  std::size_t active_ = 0;
  std::size_t generation_ = 0;
  std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace phm::feature
