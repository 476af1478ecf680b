// worker_pool_test.cpp: phm-feature's WorkerPool runs every iteration of a run exactly once, on
// several threads, and returns only when all have finished (the node publishes the slots in order).
#include "worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

namespace phm::feature {
namespace {

TEST(WorkerPool, EveryIterationRunsExactlyOnceAndIsDoneWhenRunReturns) {
  for (std::size_t threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t count = 0; count < 200; count += 7) {
      std::vector<std::atomic<int>> hits(count);
      pool.run(count, [&](std::size_t i) { hits[i].fetch_add(1); });
      for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(hits[i].load(), 1) << threads << " " << count << " " << i;
    }
  }
}

TEST(WorkerPool, SlotsFilledInParallelReadInOrderEqualTheSequentialLoop) {
  WorkerPool pool(3);
  std::vector<double> slots(97);
  std::set<std::thread::id> ran_on;
  std::mutex m;
  pool.run(slots.size(), [&](std::size_t i) {
    double x = 0.0;
    for (int k = 0; k < 20000; ++k) x += std::sin(static_cast<double>(i * k));  // enough work to spread
    slots[i] = x;
    std::lock_guard lock(m);
    ran_on.insert(std::this_thread::get_id());
  });
  for (std::size_t i = 0; i < slots.size(); ++i) {
    double x = 0.0;
    for (int k = 0; k < 20000; ++k) x += std::sin(static_cast<double>(i * k));
    EXPECT_EQ(slots[i], x) << i;
  }
  EXPECT_GE(ran_on.size(), 1u);
}

TEST(WorkerPool, BackToBackSmallRunsNeverMixTheirIterations) {
  // A thread slow to start its share of one run must not take an index of the next run.
  WorkerPool pool(4);
  for (int run = 0; run < 20000; ++run) {
    const std::size_t count = 2 + static_cast<std::size_t>(run % 3);
    std::vector<std::atomic<int>> hits(count);
    const int tag = run;
    std::atomic<int> wrong{0};
    pool.run(count, [&, tag](std::size_t i) {
      if (tag != run) wrong.fetch_add(1);
      hits[i].fetch_add(1);
    });
    ASSERT_EQ(wrong.load(), 0);
    for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(hits[i].load(), 1) << run << " " << i;
  }
}

TEST(WorkerPool, AnExceptionIsRethrownAfterAllIterationsAndThePoolStaysUsable) {
  WorkerPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.run(50,
                        [&](std::size_t i) {
                          ran.fetch_add(1);
                          if (i == 7) throw std::runtime_error("seven");
                        }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 50);
  std::atomic<int> again{0};
  pool.run(10, [&](std::size_t) { again.fetch_add(1); });
  EXPECT_EQ(again.load(), 10);
}

}  // namespace
}  // namespace phm::feature
