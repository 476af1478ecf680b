// VariateStream: the filter engine's output produced ahead of its reader, in chunks, by whichever thread gets
// there first, with the polar method's test and transform done per word; VariateReader draws from it exactly
// what EngineVariates would draw from the engine itself (random.hpp), and NormalBatch's normals.
//
// Why this is exact: the polar method (random.hpp, polar_pair) takes one 64-bit word per try, and whether a
// word is accepted, and its point (u, v, s), depend on that word alone. So the words and their points can
// be computed before anyone knows where a batch of normals or a resampling uniform will start reading; the
// reader only walks them in order: uniform01() takes the next word, polar_pair() the first accepted word at
// or after it (the rejected ones before it are consumed, as the serial loop consumes them). After the last
// draw the engine is the chunk's saved engine advanced by the words read in it.
//
// The normals too: NormalBatch::fill_from computes f = √(−2 ln s / s) over a batch's points with Eigen,
// whose assignment loop takes the points in packets of kPacket from the batch's (aligned) first point and
// the last pairs % kPacket one by one; a packet's lanes are independent, so a point's f depends only on its
// s and on which of the two paths it takes. Each chunk holds the packet path's f of every point (`fv`); the
// reader takes it for a batch's points up to the last whole packet and computes the scalar path's for the
// rest (random.hpp, polar_factor), which gives NormalBatch's normals bit for bit (tested for every batch
// size to 1000, in one stream, so from starts all over the chunks) without the transform on the reader's
// thread.
//
// A VariateTable is the first chunks of one engine state made once and shared read-only: every filter
// starts from its seed's engine (Prognoser::reset), so every history start reads the same words; a stream
// reset to that engine with the table reads it, then produces from the table's end.
//
// Threads: one reader; any number of producers. Producing is serialised by produce_mu_ (it owns engine_
// and tail_); the chunk list is linked by release/acquire on `next` (and first_own_ after a table), so a
// reader takes a produced chunk without a lock. When the next chunk is not there yet the reader produces it
// itself: it never waits for a helper that is not running. Chunks the reader has left are recycled (not a
// table's); at most max_ahead unread ones exist, the table's counted, unless the reader produces.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

namespace phm::prognostics::detail {

// Eigen's packet size for double (1 when it does not vectorise): NormalBatch's transform path, see above.
inline constexpr std::size_t kPacket = Eigen::internal::packet_traits<double>::Vectorizable
                                           ? Eigen::internal::packet_traits<double>::size
                                           : 1;

// NOLINTNEXTLINE(cppcoreguidelines-pro-type-member-init): fill() writes the arrays, see below
struct VariateChunk {
  static constexpr std::size_t kWords = 2048;
  // Written by fill() before the chunk is linked (the arrays are not zeroed on allocation). The arrays are
  // aligned for Eigen's packets (fill computes fv over them as NormalBatch does over its own).
  std::mt19937_64 engine_before;                             // the engine before this chunk's first word
  std::size_t points = 0;                                    // accepted words (polar points)
  bool shared = false;                                       // a VariateTable's: never recycled
  alignas(64) std::array<std::uint64_t, kWords> words;       // its output, in order
  alignas(64) std::array<std::uint32_t, kWords> point_word;  // index of each accepted word
  alignas(64) std::array<double, kWords> u;
  alignas(64) std::array<double, kWords> v;
  alignas(64) std::array<double, kWords + kPacket> s;   // padded to whole packets
  alignas(64) std::array<double, kWords + kPacket> fv;  // √(−2 ln s / s), Eigen's packet path
  std::atomic<VariateChunk*> next{nullptr};

  // The next kWords words of `engine` (advanced past them), tested and transformed.
  void fill(std::mt19937_64& engine);
};

// The first chunks of one engine state, made once, read by any number of streams at once.
class VariateTable {
 public:
  VariateTable(const std::mt19937_64& start, std::size_t chunks);
  VariateTable(const VariateTable&) = delete;
  VariateTable& operator=(const VariateTable&) = delete;
  [[nodiscard]] const std::mt19937_64& start() const noexcept { return start_; }
  [[nodiscard]] const std::mt19937_64& end() const noexcept { return end_; }  // after the last chunk
  [[nodiscard]] std::size_t size() const noexcept { return chunks_.size(); }
  [[nodiscard]] VariateChunk* first() const noexcept { return chunks_.front().get(); }
  [[nodiscard]] VariateChunk* last() const noexcept { return chunks_.back().get(); }

 private:
  std::mt19937_64 start_;
  std::mt19937_64 end_;
  std::vector<std::unique_ptr<VariateChunk>> chunks_;  // linked by `next`; the last one's is null
};

class VariateStream;

// Draws as EngineVariates does from the engine (the Source of ParticleFilter::step_from).
class VariateReader {
 public:
  double uniform01() {
    if (word_ == VariateChunk::kWords) next_chunk();
    return static_cast<double>(chunk_->words[word_++] >> 11) * 0x1.0p-53;
  }
  void polar_pair(double& u, double& v, double& s) { polar_points(&u, &v, &s, 1); }
  // `count` polar_pair() calls at once: the accepted points are contiguous in a chunk, so after the first
  // one (which may follow a uniform01() word) they are copied by runs.
  void polar_points(double* u, double* v, double* s, std::size_t count) {
    while (count > 0) {
      while (point_ < chunk_->points && chunk_->point_word[point_] < word_) ++point_;
      if (point_ == chunk_->points) {
        next_chunk();
        continue;
      }
      const std::size_t run = std::min(count, chunk_->points - point_);
      std::copy_n(chunk_->u.data() + point_, run, u);
      std::copy_n(chunk_->v.data() + point_, run, v);
      std::copy_n(chunk_->s.data() + point_, run, s);
      point_ += run;
      word_ = chunk_->point_word[point_ - 1] + 1;
      u += run;
      v += run;
      s += run;
      count -= run;
    }
  }
  // n normals as NormalBatch::fill_from draws them from polar_pair() (its layout: u·f of the first n/2
  // points, then v·f of all (n+1)/2).
  void normals(double* out, std::size_t n);
  // The engine after every word read so far.
  [[nodiscard]] std::mt19937_64 engine() const;

 private:
  friend class VariateStream;
  explicit VariateReader(VariateStream& stream) : stream_(&stream) {}
  void next_chunk();

  VariateStream* stream_;
  VariateChunk* chunk_ = nullptr;
  std::size_t word_ = 0;   // next word of chunk_
  std::size_t point_ = 0;  // next accepted point of chunk_ to look at
};

class VariateStream {
 public:
  // max_ahead: the chunks a helper keeps produced and unread; it sleeps until half of them are read.
  explicit VariateStream(std::size_t max_ahead);
  VariateStream(const std::mt19937_64& engine, std::size_t max_ahead);
  VariateStream(const VariateStream&) = delete;
  VariateStream& operator=(const VariateStream&) = delete;
  ~VariateStream();

  // Starts over from `engine` (no thread may be using the stream); the chunks are kept for reuse. With a
  // table whose start() is `engine`, the reader reads the table first (the stream holds it till the next
  // reset); any other table is ignored.
  void reset(const std::mt19937_64& engine, std::shared_ptr<const VariateTable> table = nullptr);
  [[nodiscard]] VariateReader& reader() noexcept { return reader_; }

  // For a helper thread: produces one chunk if fewer than max_ahead are unread; false if none was needed.
  bool produce_if_behind();
  // Blocks until half of max_ahead are read or close() is called; false once closed.
  bool wait_until_behind();
  void close();

 private:
  friend class VariateReader;
  void produce_locked();  // produce_mu_ held: one chunk appended to the list
  VariateChunk* next_for_reader(VariateChunk* current);
  // The chunk after `current` once produced, else null.
  VariateChunk* successor(const VariateChunk* current) const {
    if (table_ != nullptr && current == table_->last()) return first_own_.load(std::memory_order_acquire);
    return current->next.load(std::memory_order_acquire);
  }

  std::mutex produce_mu_;                     // owns engine_, tail_
  std::atomic<bool> produce_mu_busy_{false};  // a helper is producing (the reader waits for it, spinning)
  std::mt19937_64 engine_;
  VariateChunk* tail_ = nullptr;                   // the last produced chunk (null: none since the table)
  std::shared_ptr<const VariateTable> table_;      // set by reset() only
  std::atomic<VariateChunk*> first_own_{nullptr};  // after a table: the first chunk produced

  std::mutex mu_;  // owns owned_, free_, produced_, read_, closed_
  std::condition_variable behind_;
  std::vector<std::unique_ptr<VariateChunk>> owned_;
  std::vector<VariateChunk*> free_;
  std::size_t produced_ = 0;
  std::size_t read_ = 0;  // chunks the reader has left
  std::size_t max_ahead_;
  bool closed_ = false;

  VariateReader reader_;
};

}  // namespace phm::prognostics::detail
