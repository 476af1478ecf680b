// state_writer_test.cpp: StateWriter (common/include/phm/common/state_writer.hpp) records what the loop
// hands over, in order, as consistent cuts, and tells the loop about marks not yet committed.
#include "phm/common/state_writer.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <tuple>

namespace phm::state {
namespace {

class StateWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("phm-state-writer-" + std::to_string(getpid()) + "-" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path db() const { return dir_ / "s.db"; }
  std::filesystem::path dir_;
};

TEST_F(StateWriterTest, FlushMakesEveryHandedBatchReadableFromAnotherConnection) {
  StateStore reader(db());
  StateWriter writer(db());
  for (uint64_t k = 1; k <= 50; ++k) {
    StateWriter::Batch b;
    b.put("ns", "a", [k] { return "state after " + std::to_string(k); });
    b.mark_processed("ns", "a", k);
    writer.commit(std::move(b));
  }
  writer.flush();
  EXPECT_EQ(reader.get("ns", "a"), "state after 50");
  for (uint64_t k = 1; k <= 50; ++k) EXPECT_TRUE(reader.processed("ns", "a", k)) << k;
  EXPECT_FALSE(writer.pending_processed("ns", "a", 50));
  EXPECT_GE(writer.transactions(), 1u);
  EXPECT_LE(writer.transactions(), 50u);
}

TEST_F(StateWriterTest, AMarkIsPendingOrCommittedNeverNeither) {
  StateStore reader(db());
  StateWriter writer(db());
  for (uint64_t k = 1; k <= 200; ++k) {
    StateWriter::Batch b;
    b.put("ns", "a", [k] { return std::to_string(k); });
    b.mark_processed("ns", "a", k);
    writer.commit(std::move(b));
    // The loop's check: pending first, then the store (as the nodes do).
    EXPECT_TRUE(writer.pending_processed("ns", "a", k) || reader.processed("ns", "a", k)) << k;
  }
}

TEST_F(StateWriterTest, TheStoreAlwaysHoldsTheStateOfOneWholeBatch) {
  // Two keys written by every batch with the same number: a reader must never see them differ.
  StateStore reader(db());
  StateWriter writer(db());
  for (uint64_t k = 1; k <= 300; ++k) {
    StateWriter::Batch b;
    b.put("ns", "x", [k] { return std::to_string(k); });
    b.put("ns", "y", [k] { return std::to_string(k); });
    writer.commit(std::move(b));
    const auto rows = reader.list("ns");  // one statement: one snapshot of the store
    if (rows.empty()) continue;
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0].second, rows[1].second) << "a transaction split a batch";
  }
  writer.flush();
  EXPECT_EQ(reader.get("ns", "x"), "300");
}

TEST_F(StateWriterTest, TheDestructorCommitsWhatIsPending) {
  {
    StateWriter writer(db());
    StateWriter::Batch b;
    b.put("ns", "a", [] { return std::string("last"); });
    b.mark_processed("ns", "a", 7);
    writer.commit(std::move(b));
  }
  StateStore reader(db());
  EXPECT_EQ(reader.get("ns", "a"), "last");
  EXPECT_TRUE(reader.processed("ns", "a", 7));
}

TEST_F(StateWriterTest, AFailureOfTheWriterThreadReachesTheLoop) {
  StateWriter writer(db());
  StateWriter::Batch b;
  b.put("ns", "a", []() -> std::string { throw std::runtime_error("serialisation failed"); });
  writer.commit(std::move(b));
  EXPECT_THROW(writer.flush(), std::runtime_error);
  StateWriter::Batch next;
  next.mark_processed("ns", "a", 1);
  EXPECT_THROW(writer.commit(std::move(next)), std::runtime_error);
}

// Group commit with an interval far longer than the test: batches handed over after the first
// transaction wait for it, and only flush(), the marks' bound and the destructor end the wait (the
// test would hang, and time out, if one of them did not).
TEST_F(StateWriterTest, BatchesShareATransactionUntilFlushTheBoundOrTheDestructorEndTheWait) {
  StateStore reader(db());
  {
    StateWriter writer(db(), 8, std::chrono::hours(1));
    for (uint64_t k = 1; k <= 100; ++k) {
      StateWriter::Batch b;
      b.put("ns", "a", [k] { return std::to_string(k); });
      writer.commit(std::move(b));
    }
    writer.flush();
    EXPECT_EQ(reader.get("ns", "a"), "100");
    // The first batch may begin a transaction at once; the others share the one flush() began.
    EXPECT_LE(writer.transactions(), 2u);
    // 20 marks against a bound of 8: commit() blocks at 8 in flight, the writer begins a transaction
    // at 4 without waiting for the interval.
    const uint64_t before = writer.transactions();
    for (uint64_t k = 1; k <= 20; ++k) {
      StateWriter::Batch b;
      b.mark_processed("ns", "a", k);
      writer.commit(std::move(b));
      EXPECT_TRUE(writer.pending_processed("ns", "a", k) || reader.processed("ns", "a", k)) << k;
    }
    EXPECT_GE(writer.transactions(), before + 2);
    StateWriter::Batch last;
    last.put("ns", "a", [] { return std::string("last"); });
    writer.commit(std::move(last));
  }
  EXPECT_EQ(reader.get("ns", "a"), "last");
  for (uint64_t k = 1; k <= 20; ++k) EXPECT_TRUE(reader.processed("ns", "a", k)) << k;
}

// A long life: many more test ids per actuator than the replay can redeliver. The marks the replay can
// no longer ask for are pruned, so the table stays bounded per actuator; the newest kKeptMarks of each
// actuator (at least twice the replay depth) are all still there, across a reopen and a second writer.
TEST_F(StateWriterTest, ProcessedMarksStayBoundedPerActuatorAndTheNewestAreKept) {
  constexpr uint64_t kIds = 3 * StateWriter::kKeptMarks + 37;
  static_assert(StateWriter::kKeptMarks >= static_cast<std::size_t>(dds::qos::kReplayDepth));
  for (int life = 0; life < 2; ++life) {  // a restart in the middle
    StateWriter writer(db());
    const uint64_t first = life == 0 ? 1 : kIds / 2 + 1;
    const uint64_t last = life == 0 ? kIds / 2 : kIds;
    for (uint64_t k = first; k <= last;) {
      StateWriter::Batch b;
      for (int n = 0; n < 10 && k <= last; ++n, ++k) {
        b.mark_processed("ns", "a", k);
        b.mark_processed("ns", "b", 2 * k);  // another actuator, sparse ids
        b.mark_processed("other", "a", k);   // another service's namespace
      }
      writer.commit(std::move(b));
    }
    writer.flush();
  }
  StateStore reader(db());
  const auto count = [&](const std::string& ns, const std::string& actuator, uint64_t stride) {
    std::size_t kept = 0;
    for (uint64_t k = 1; k <= kIds; ++k) kept += reader.processed(ns, actuator, stride * k);
    return kept;
  };
  for (const auto& [ns, actuator, stride] :
       {std::tuple<std::string, std::string, uint64_t>{"ns", "a", 1}, {"ns", "b", 2}, {"other", "a", 1}}) {
    SCOPED_TRACE(ns + "/" + actuator);
    const std::size_t kept = count(ns, actuator, stride);
    EXPECT_GE(kept, StateWriter::kKeptMarks);
    EXPECT_LT(kept, StateWriter::kKeptMarks + StateWriter::kPruneEvery);
    // The newest kKeptMarks are all there: whatever the replay can redeliver is recognised.
    for (uint64_t k = kIds - StateWriter::kKeptMarks + 1; k <= kIds; ++k) {
      ASSERT_TRUE(reader.processed(ns, actuator, stride * k)) << k;
    }
  }
}

}  // namespace
}  // namespace phm::state
