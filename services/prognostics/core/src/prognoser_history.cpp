// Prognoser::initialize from a VariateStream (prognoser.hpp): on two threads, the model chain on a helper and the
// filter cycles on the caller, and on one or two, the variates read from a table made ahead; the result is
// the serial one bit for bit.
//
// Why the split is exact: advance_model() (validation, window, Eq. 24 tuning) never reads the filter, so
// the chain of models, and with it every filter call's arguments, can run ahead of the filter; and the
// filter's variates come from a VariateStream, which reads the engine's output as the engine itself would
// be read (variate_stream.hpp). The caller does the chain's next sample itself when it finds it not done,
// and produces its own variates when none are ready: a helper that never runs (or is busy with another
// caller's history) makes this the serial loop.
//
// The helper is one thread per process, started on first use and kept, with its variate chunks, so that a
// first estimate pays neither a thread's creation nor page faults (history_helper.hpp). What it throws is
// rethrown here, on the caller's thread.
//
// The variates themselves are made before any history comes: every start resets the filter to its seed's
// engine, so every start reads the same first words. prepare_history_start() makes them once per process
// and seed, as a VariateTable (variate_stream.hpp) long enough for a history of the given size, and every
// later start reads it, from any thread, with the polar method's test and transform already done.
#include "phm/prognostics/prognoser.hpp"

#include "history_helper.hpp"
#include "variate_stream.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <thread>
#include <utility>
#include <vector>

namespace phm::prognostics {

namespace {

constexpr std::size_t kModelBatch = 2;   // samples of the model chain per turn of the helper
constexpr std::size_t kModelAhead = 8;   // the helper keeps the chain this many samples ahead of the filter
constexpr std::size_t kChunksAhead = 8;  // variate chunks (2048 words, ~3 filter cycles each) made ahead

// The VariateTables made so far, by seed: one per filter seed in use (the services use one).
class TableCache {
 public:
  static TableCache& instance() {
    static TableCache cache;
    return cache;
  }
  [[nodiscard]] std::shared_ptr<const detail::VariateTable> find(std::uint64_t seed) {
    const std::lock_guard<std::mutex> lock(mu_);
    const auto it = tables_.find(seed);
    return it == tables_.end() ? nullptr : it->second;
  }
  // Makes (outside the lock) a table of `chunks` unless one that long is there already.
  void prepare(std::uint64_t seed, std::size_t chunks) {
    const std::shared_ptr<const detail::VariateTable> have = find(seed);
    if (have != nullptr && have->size() >= chunks) return;
    auto made = std::make_shared<const detail::VariateTable>(std::mt19937_64(seed), chunks);
    const std::lock_guard<std::mutex> lock(mu_);
    std::shared_ptr<const detail::VariateTable>& slot = tables_[seed];
    if (slot == nullptr || slot->size() < made->size()) slot = std::move(made);
  }

 private:
  std::mutex mu_;
  std::map<std::uint64_t, std::shared_ptr<const detail::VariateTable>> tables_;
};

}  // namespace

detail::HistoryHelper& detail::HistoryHelper::instance() {
  static HistoryHelper helper(kChunksAhead);
  return helper;
}

std::size_t Prognoser::history_start_chunks(const PrognoserConfig& config, std::size_t history_size) {
  // Per accepted sample at most one filter call: two batches of N normals ((N + 1) / 2 polar points each,
  // an accepted point per π/4 words on average) and a resampling uniform; 3 % over the mean, plus a chunk.
  const double points = static_cast<double>(history_size + 1) * 2.0 *
                        // NOLINTNEXTLINE(bugprone-integer-division): (N + 1) / 2 whole points, as the filter draws
                        static_cast<double>((config.filter.particle_count + 1) / 2);
  const double words = (points / (std::numbers::pi / 4.0) + static_cast<double>(history_size)) * 1.03;
  return static_cast<std::size_t>(std::ceil(words / static_cast<double>(detail::VariateChunk::kWords))) + 1;
}

void Prognoser::prepare_history_start(const PrognoserConfig& config, std::size_t history_size) {
  TableCache::instance().prepare(config.filter.seed, history_start_chunks(config, history_size));
}

std::shared_ptr<const detail::VariateTable> Prognoser::history_table(const PrognoserConfig& config) {
  return TableCache::instance().find(config.filter.seed);
}

HistoryResult Prognoser::initialize_from_stream(std::span<const FeatureSample> history, bool helper_wanted,
                                                std::shared_ptr<const detail::VariateTable> table) {
  reset();
  const std::size_t n = history.size();
  std::vector<FilterCall> calls(n);
  std::vector<char> accepted(n, 0);
  std::mutex model_mu;                    // owns the model chain (every member but filter_) and `done`
  std::size_t done = 0;                   // samples through advance_model
  std::atomic<std::size_t> ready{0};      // = done, published after calls[0, done) are written
  std::atomic<std::size_t> filter_at{0};  // the sample the caller's filter is on
  std::atomic<bool> filter_started{false};
  std::atomic<bool> abandon{false};  // the caller left early (an exception)
  const auto advance_to = [&](std::size_t upto) {
    const std::lock_guard<std::mutex> lock(model_mu);
    for (; done < upto; ++done) {
      const StepResult r = advance_model(history[done].flight_hours, history[done].feature, calls[done]);
      accepted[done] = r.accepted ? 1 : 0;
    }
    ready.store(done, std::memory_order_release);
  };

  detail::HistoryHelper* const helper = helper_wanted ? &detail::HistoryHelper::instance() : nullptr;
  const bool with_helper = helper != nullptr && helper->try_reserve();
  std::optional<detail::VariateStream> own_stream;  // without the helper: the caller produces everything
  detail::VariateStream& stream = with_helper ? helper->stream() : own_stream.emplace(kChunksAhead);
  stream.reset(filter_.engine(), std::move(table));

  // The helper: variates while the caller tunes the model up to the filter's start (nothing to overlap
  // with before it); from the start on, the chain kept kModelAhead samples ahead of the filter and
  // variates in between; once the chain is done, variates until the filter is.
  auto helper_side = [&] {
    for (;;) {
      if (abandon.load(std::memory_order_relaxed)) break;
      const std::size_t r = ready.load(std::memory_order_acquire);
      if (r >= n) break;
      const bool running = filter_started.load(std::memory_order_acquire);
      if (running && r < filter_at.load(std::memory_order_relaxed) + kModelAhead) {
        advance_to(std::min(n, r + kModelBatch));
      } else if (!stream.produce_if_behind()) {
        if (running) {
          advance_to(std::min(n, r + kModelBatch));
        } else {
          std::this_thread::yield();
        }
      }
    }
    while (stream.wait_until_behind()) stream.produce_if_behind();
  };
  using HelperSide = decltype(helper_side);
  struct Finish {                   // on every exit, exceptions included: the helper stops before the locals it uses go
    detail::HistoryHelper* helper;  // null without it, or once finished
    detail::VariateStream& stream;
    std::atomic<bool>& abandon;
    // What the helper threw (null if nothing).
    std::exception_ptr now() {
      abandon.store(true, std::memory_order_relaxed);
      stream.close();
      return helper != nullptr ? std::exchange(helper, nullptr)->finish() : nullptr;
    }
    ~Finish() { now(); }  // the caller is leaving with an exception of its own: the helper's is dropped
  } finish{with_helper ? helper : nullptr, stream, abandon};
  if (with_helper) helper->start([](void* side) { (*static_cast<HelperSide*>(side))(); }, &helper_side);

  detail::VariateReader& reader = stream.reader();
  for (std::size_t i = 0; i < n; ++i) {
    // The helper threw (it may have left the sample it was on half done): stop and rethrow its exception.
    if (with_helper && helper->failed()) break;
    filter_at.store(i, std::memory_order_relaxed);
    if (ready.load(std::memory_order_acquire) <= i) advance_to(i + 1);
    const FilterCall& c = calls[i];
    if (c.kind == FilterCall::Kind::kStep) {
      filter_.step_from(reader, c.p0, c.p1, c.p2, c.p3);
    } else if (c.kind == FilterCall::Kind::kInitialize) {
      filter_.initialize_from(reader, c.p0, c.p1);
      filter_started.store(true, std::memory_order_release);
    }
  }
  filter_.set_engine(reader.engine());
  if (const std::exception_ptr helper_error = finish.now()) std::rethrow_exception(helper_error);

  HistoryResult out;
  for (const char a : accepted) ++(a != 0 ? out.accepted : out.rejected);
  return out;
}

}  // namespace phm::prognostics
