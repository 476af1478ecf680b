// VariateStream: the filter engine's output produced ahead of its reader, in chunks, by whichever thread gets
// there first, with the polar method's test done per word; VariateReader draws from it exactly what
// EngineVariates would draw from the engine itself (random.hpp).
//
// Why this is exact: the polar method (random.hpp, polar_pair) takes one 64-bit word per try, and whether a
// word is accepted, and its point (u, v, s), depend on that word alone. So the words and their points can
// be computed before anyone knows where a batch of normals or a resampling uniform will start reading; the
// reader only walks them in order: uniform01() takes the next word, polar_pair() the first accepted word at
// or after it (the rejected ones before it are consumed, as the serial loop consumes them). The transform
// of the points into normals stays in NormalBatch (the same code on the same inputs), and after the last
// draw the engine is the chunk's saved engine advanced by the words read in it.
//
// Threads: one reader; any number of producers. Producing is serialised by produce_mu_ (it owns engine_
// and tail_); the chunk list is linked by release/acquire on `next`, so a reader takes a produced chunk
// without a lock. When the next chunk is not there yet the reader produces it itself: it never waits for a
// helper that is not running. Chunks the reader has left are recycled; at most max_ahead unread ones exist
// unless the reader produces.
#pragma once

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

struct VariateChunk {
  static constexpr std::size_t kWords = 2048;
  // Written by produce_locked() before the chunk is linked (the arrays are not zeroed on allocation).
  std::mt19937_64 engine_before;                // the engine before this chunk's first word
  std::array<std::uint64_t, kWords> words;      // its output, in order
  std::size_t points = 0;                       // accepted words (polar points)
  std::array<std::uint32_t, kWords> point_word;  // index of each accepted word
  std::array<double, kWords> u;
  std::array<double, kWords> v;
  std::array<double, kWords> s;
  std::atomic<VariateChunk*> next{nullptr};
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

  // Starts over from `engine` (no thread may be using the stream); the chunks are kept for reuse.
  void reset(const std::mt19937_64& engine);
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

  std::mutex produce_mu_;  // owns engine_, tail_
  std::atomic<bool> produce_mu_busy_{false};  // a helper is producing (the reader waits for it, spinning)
  std::mt19937_64 engine_;
  VariateChunk* tail_ = nullptr;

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
