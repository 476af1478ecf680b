// VariateStream: see variate_stream.hpp.
#include "variate_stream.hpp"

#include "phm/prognostics/random.hpp"

#include <cassert>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace phm::prognostics::detail {

namespace {
// Pause instructions the reader spins for while a helper produces (a pause is 10 to 140 cycles, by CPU:
// 20 to 270 µs at 2 GHz). Only while the helper holds the engine, so the reader could not produce instead.
constexpr int kSpins = 4000;
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}
}  // namespace

void VariateChunk::fill(std::mt19937_64& engine) {
  engine_before = engine;
  // The arithmetic of polar_pair (random.hpp), word by word.
  std::size_t k = 0;
  for (std::size_t i = 0; i < kWords; ++i) {
    const std::uint64_t bits = engine();
    words[i] = bits;
    const double pu = static_cast<double>(bits >> 32) * 0x1.0p-31 - 1.0;
    const double pv = static_cast<double>(bits & 0xffffffffULL) * 0x1.0p-31 - 1.0;
    const double ps = pu * pu + pv * pv;
    if (!(ps >= 1.0 || ps == 0.0)) {
      point_word[k] = static_cast<std::uint32_t>(i);
      u[k] = pu;
      v[k] = pv;
      s[k] = ps;
      ++k;
    }
  }
  points = k;
  // NormalBatch's transform (random.hpp), in whole aligned packets: every point takes the packet path.
  const std::size_t padded = (k + kPacket - 1) / kPacket * kPacket;
  for (std::size_t i = k; i < padded; ++i) s[i] = 0.5;
  const Eigen::Map<const Eigen::ArrayXd, Eigen::AlignedMax> sm(s.data(), static_cast<Eigen::Index>(padded));
  Eigen::Map<Eigen::ArrayXd, Eigen::AlignedMax> fm(fv.data(), static_cast<Eigen::Index>(padded));
  fm = (-2.0 * sm.log() / sm).sqrt();
}

VariateTable::VariateTable(const std::mt19937_64& start, std::size_t chunks) : start_(start), end_(start) {
  chunks_.reserve(std::max<std::size_t>(chunks, 1));
  for (std::size_t i = 0; i < std::max<std::size_t>(chunks, 1); ++i) {
    std::unique_ptr<VariateChunk> c(new VariateChunk);
    c->shared = true;
    c->fill(end_);
    if (!chunks_.empty()) chunks_.back()->next.store(c.get(), std::memory_order_relaxed);
    chunks_.push_back(std::move(c));
  }
}

void VariateReader::normals(double* out, std::size_t n) {
  const std::size_t pairs = (n + 1) / 2;
  const std::size_t half = n / 2;
  const std::size_t packed = pairs / kPacket * kPacket;  // NormalBatch's points on Eigen's packet path
  std::size_t j = 0;
  while (j < pairs) {
    while (point_ < chunk_->points && chunk_->point_word[point_] < word_) ++point_;
    if (point_ == chunk_->points) {
      next_chunk();
      continue;
    }
    const VariateChunk& c = *chunk_;
    const std::size_t run = std::min(pairs - j, c.points - point_);
    for (std::size_t k = point_; k < point_ + run; ++k, ++j) {
      const double f = j < packed ? c.fv[k] : polar_factor(c.s[k]);
      if (j < half) out[j] = c.u[k] * f;
      out[half + j] = c.v[k] * f;
    }
    point_ += run;
    word_ = c.point_word[point_ - 1] + 1;
  }
}

std::mt19937_64 VariateReader::engine() const {
  std::mt19937_64 e = chunk_->engine_before;
  e.discard(word_);
  return e;
}

void VariateReader::next_chunk() {
  chunk_ = stream_->next_for_reader(chunk_);
  word_ = 0;
  point_ = 0;
}

VariateStream::VariateStream(std::size_t max_ahead) : max_ahead_(max_ahead < 2 ? 2 : max_ahead), reader_(*this) {}

VariateStream::VariateStream(const std::mt19937_64& engine, std::size_t max_ahead) : VariateStream(max_ahead) {
  reset(engine);
}

void VariateStream::reset(const std::mt19937_64& engine, std::shared_ptr<const VariateTable> table) {
  if (table != nullptr && !(table->start() == engine)) table.reset();
  {
    const std::lock_guard<std::mutex> lock(mu_);
    free_.clear();
    for (const std::unique_ptr<VariateChunk>& c : owned_) free_.push_back(c.get());
    produced_ = table != nullptr ? table->size() : 0;
    read_ = 0;
    closed_ = false;
  }
  const std::lock_guard<std::mutex> lock(produce_mu_);
  table_ = std::move(table);
  first_own_.store(nullptr, std::memory_order_relaxed);
  tail_ = nullptr;
  if (table_ != nullptr) {
    engine_ = table_->end();
    reader_.chunk_ = table_->first();
  } else {
    engine_ = engine;
    produce_locked();
    reader_.chunk_ = tail_;
  }
  reader_.word_ = 0;
  reader_.point_ = 0;
}

VariateStream::~VariateStream() = default;

void VariateStream::produce_locked() {
  VariateChunk* c = nullptr;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    if (!free_.empty()) {
      c = free_.back();
      free_.pop_back();
    } else {
      owned_.push_back(std::unique_ptr<VariateChunk>(new VariateChunk));  // default-initialised: not zeroed
      c = owned_.back().get();
    }
  }
  c->next.store(nullptr, std::memory_order_relaxed);
  c->fill(engine_);
  if (tail_ != nullptr) {
    tail_->next.store(c, std::memory_order_release);
  } else if (table_ != nullptr) {
    first_own_.store(c, std::memory_order_release);
  }
  tail_ = c;
  const std::lock_guard<std::mutex> lock(mu_);
  ++produced_;
}

bool VariateStream::produce_if_behind() {
  {
    const std::lock_guard<std::mutex> lock(mu_);
    if (closed_ || produced_ - read_ >= max_ahead_) return false;
  }
  const std::lock_guard<std::mutex> lock(produce_mu_);
  produce_mu_busy_.store(true, std::memory_order_relaxed);
  produce_locked();
  produce_mu_busy_.store(false, std::memory_order_relaxed);
  return true;
}

bool VariateStream::wait_until_behind() {
  std::unique_lock<std::mutex> lock(mu_);
  behind_.wait(lock, [this] { return closed_ || produced_ - read_ <= max_ahead_ / 2; });
  return !closed_;
}

void VariateStream::close() {
  {
    const std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  behind_.notify_all();
}

VariateChunk* VariateStream::next_for_reader(VariateChunk* current) {
  VariateChunk* next = successor(current);
  // A helper producing it now is done within a chunk's time (about 10 µs here): wait for it without
  // sleeping (a futex wake-up costs more), then lock and, if it is still not there, produce it here.
  for (int i = 0; next == nullptr && i < kSpins && produce_mu_busy_.load(std::memory_order_relaxed); ++i) {
    cpu_relax();
    next = successor(current);
  }
  if (next == nullptr) {
    // Not produced yet: produce it here (or wait for the producer that holds the lock, then look again).
    const std::lock_guard<std::mutex> lock(produce_mu_);
    next = successor(current);
    if (next == nullptr) {
      assert(current == tail_ || (tail_ == nullptr && current == table_->last()));
      produce_locked();
      next = successor(current);
    }
  }
  bool wake = false;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    if (!current->shared) free_.push_back(current);  // not the tail: it has a next
    ++read_;
    wake = produced_ - read_ == max_ahead_ / 2;  // a sleeping helper waits for this
  }
  if (wake) behind_.notify_one();
  return next;
}

}  // namespace phm::prognostics::detail
