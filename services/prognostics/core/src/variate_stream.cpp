// VariateStream: see variate_stream.hpp.
#include "variate_stream.hpp"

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

void VariateStream::reset(const std::mt19937_64& engine) {
  {
    const std::lock_guard<std::mutex> lock(mu_);
    free_.clear();
    for (const std::unique_ptr<VariateChunk>& c : owned_) free_.push_back(c.get());
    produced_ = 0;
    read_ = 0;
    closed_ = false;
  }
  const std::lock_guard<std::mutex> lock(produce_mu_);
  engine_ = engine;
  tail_ = nullptr;
  produce_locked();
  reader_.chunk_ = tail_;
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
  c->engine_before = engine_;
  // The arithmetic of polar_pair (random.hpp), word by word.
  std::size_t k = 0;
  for (std::size_t i = 0; i < VariateChunk::kWords; ++i) {
    const std::uint64_t bits = engine_();
    c->words[i] = bits;
    const double u = static_cast<double>(bits >> 32) * 0x1.0p-31 - 1.0;
    const double v = static_cast<double>(bits & 0xffffffffULL) * 0x1.0p-31 - 1.0;
    const double s = u * u + v * v;
    if (!(s >= 1.0 || s == 0.0)) {
      c->point_word[k] = static_cast<std::uint32_t>(i);
      c->u[k] = u;
      c->v[k] = v;
      c->s[k] = s;
      ++k;
    }
  }
  c->points = k;
  if (tail_ != nullptr) tail_->next.store(c, std::memory_order_release);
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
  VariateChunk* next = current->next.load(std::memory_order_acquire);
  // A helper producing it now is done within a chunk's time (about 10 µs here): wait for it without
  // sleeping (a futex wake-up costs more), then lock and, if it is still not there, produce it here.
  for (int i = 0; next == nullptr && i < kSpins && produce_mu_busy_.load(std::memory_order_relaxed); ++i) {
    cpu_relax();
    next = current->next.load(std::memory_order_acquire);
  }
  if (next == nullptr) {
    // Not produced yet: produce it here (or wait for the producer that holds the lock, then look again).
    const std::lock_guard<std::mutex> lock(produce_mu_);
    next = current->next.load(std::memory_order_acquire);
    if (next == nullptr) {
      assert(current == tail_);
      produce_locked();
      next = current->next.load(std::memory_order_acquire);
    }
  }
  bool wake = false;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    free_.push_back(current);  // not the tail: it has a next
    ++read_;
    wake = produced_ - read_ == max_ahead_ / 2;  // a sleeping helper waits for this
  }
  if (wake) behind_.notify_one();
  return next;
}

}  // namespace phm::prognostics::detail
