// state_store.hpp: the embedded store for state that took flights to build (SQLite, WAL mode).
//
// A key-value table per namespace (one per service) with blob values the services serialise
// themselves, plus a "processed" set of (actuator, test id) so a sample replayed after a restart
// is recognised and not counted twice (kept bounded by StateWriter: prune_processed), plus a
// "quarantine" table of the rows a service could not read back (quarantine). Writes of one sample's consequences go in one transaction,
// so a SIGKILL leaves either the state before or the state after the sample, never a mix.
// WAL with synchronous=NORMAL: a committed transaction survives any process crash; a power cut can
// lose the newest transactions (never corrupt the file), which the upstream replay then re-delivers.
// A StateStore is used by one thread at a time (each service's loop and each StateWriter has its own):
// its statements are prepared once and kept (SQLite's parser was most of a commit's time).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace phm::state {

class StateStoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateStore {
 public:
  // Opens (creating if needed) the database file; the directory must exist.
  explicit StateStore(const std::filesystem::path& file);
  ~StateStore();
  StateStore(const StateStore&) = delete;
  StateStore& operator=(const StateStore&) = delete;
  StateStore(StateStore&& other) noexcept;
  StateStore& operator=(StateStore&& other) noexcept;

  std::optional<std::string> get(std::string_view ns, std::string_view key) const;
  void put(std::string_view ns, std::string_view key, std::string_view value);
  void erase(std::string_view ns, std::string_view key);
  std::vector<std::pair<std::string, std::string>> list(std::string_view ns) const;

  // Moves the row (ns, key) to the quarantine table with the reason it could not be read back, in one
  // transaction: a corrupt row is kept for inspection and no longer read at start-up.
  void quarantine(std::string_view ns, std::string_view key, std::string_view reason);
  // The quarantined rows of a namespace: (key, reason), oldest first.
  std::vector<std::pair<std::string, std::string>> quarantined(std::string_view ns) const;

  bool processed(std::string_view ns, std::string_view actuator, uint64_t test_id) const;
  void mark_processed(std::string_view ns, std::string_view actuator, uint64_t test_id);
  // Deletes the marks of (ns, actuator) older than its newest `keep` (by test id); 0 keeps all.
  void prune_processed(std::string_view ns, std::string_view actuator, std::size_t keep);

  // Runs fn inside BEGIN IMMEDIATE ... COMMIT; rolls back and rethrows if fn throws.
  void transaction(const std::function<void()>& fn);

  const std::filesystem::path& path() const { return path_; }

 private:
  // The statements used more than once, prepared on first use and kept until the store is closed.
  enum Statement : std::size_t {
    kGet,
    kPut,
    kErase,
    kList,
    kProcessed,
    kMarkProcessed,
    kPruneProcessed,
    kBegin,
    kCommit,
    kRollback,
    kCount
  };
  sqlite3_stmt* statement(Statement which) const;
  void run(Statement which) const;
  void close() noexcept;
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  mutable std::array<sqlite3_stmt*, kCount> statements_{};
};

}  // namespace phm::state
