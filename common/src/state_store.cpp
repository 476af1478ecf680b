// state_store.cpp: SQLite implementation of StateStore (see state_store.hpp).
#include "phm/common/state_store.hpp"

#include <sqlite3.h>

#include <array>
#include <memory>
#include <string>

namespace phm::state {

namespace {

constexpr std::array<const char*, 10> kSql = {
    "SELECT value FROM kv WHERE ns = ?1 AND key = ?2",
    "INSERT INTO kv (ns, key, value) VALUES (?1, ?2, ?3) ON CONFLICT (ns, key) DO UPDATE SET value = excluded.value",
    "DELETE FROM kv WHERE ns = ?1 AND key = ?2",
    "SELECT key, value FROM kv WHERE ns = ?1 ORDER BY key",
    "SELECT 1 FROM processed WHERE ns = ?1 AND actuator = ?2 AND test_id = ?3",
    "INSERT OR IGNORE INTO processed (ns, actuator, test_id) VALUES (?1, ?2, ?3)",
    "DELETE FROM processed WHERE ns = ?1 AND actuator = ?2 AND test_id < (SELECT test_id FROM processed"
    " WHERE ns = ?1 AND actuator = ?2 ORDER BY test_id DESC LIMIT 1 OFFSET ?3)",
    "BEGIN IMMEDIATE",
    "COMMIT",
    "ROLLBACK",
};

void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StateStoreError(std::string("'") + sql + "': " + msg);
  }
}

// A kept statement for the length of one use: reset, with its bindings cleared, however the use
// ends (an exception included), so the next use starts clean and no read stays open.
class Use {
 public:
  explicit Use(sqlite3_stmt* s) : s_(s) {}
  ~Use() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  Use(const Use&) = delete;
  Use& operator=(const Use&) = delete;
  sqlite3_stmt* get() const { return s_; }

 private:
  sqlite3_stmt* s_;
};

void bind_text(sqlite3* db, sqlite3_stmt* s, int idx, std::string_view v) {
  if (sqlite3_bind_text(s, idx, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK) {
    throw StateStoreError(std::string("bind: ") + sqlite3_errmsg(db));
  }
}

void step_done(sqlite3* db, sqlite3_stmt* s) {
  if (sqlite3_step(s) != SQLITE_DONE) throw StateStoreError(std::string("step: ") + sqlite3_errmsg(db));
}

}  // namespace

StateStore::StateStore(const std::filesystem::path& file) : path_(file) {
  static_assert(kSql.size() == kCount);
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StateStoreError("cannot open state store '" + file.string() + "': " + msg);
  }
  try {
    sqlite3_busy_timeout(db_, 5000);
    exec(db_, "PRAGMA journal_mode=WAL");
    exec(db_, "PRAGMA synchronous=NORMAL");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS kv (ns TEXT NOT NULL, key TEXT NOT NULL, value BLOB NOT NULL,"
         " PRIMARY KEY (ns, key)) WITHOUT ROWID");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS quarantine (ns TEXT NOT NULL, key TEXT NOT NULL, value BLOB, reason TEXT NOT NULL,"
         " quarantined_at TEXT NOT NULL DEFAULT CURRENT_TIMESTAMP)");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS processed (ns TEXT NOT NULL, actuator TEXT NOT NULL, test_id INTEGER NOT NULL,"
         " PRIMARY KEY (ns, actuator, test_id)) WITHOUT ROWID");
  } catch (...) {
    close();
    throw;
  }
}

StateStore::~StateStore() { close(); }

void StateStore::close() noexcept {
  for (sqlite3_stmt*& s : statements_) {
    sqlite3_finalize(s);  // a no-op on null
    s = nullptr;
  }
  if (db_ != nullptr) sqlite3_close(db_);
  db_ = nullptr;
}

StateStore::StateStore(StateStore&& other) noexcept
    : path_(std::move(other.path_)),
      db_(std::exchange(other.db_, nullptr)),
      statements_(std::exchange(other.statements_, {})) {}

StateStore& StateStore::operator=(StateStore&& other) noexcept {
  std::swap(path_, other.path_);
  std::swap(db_, other.db_);
  std::swap(statements_, other.statements_);
  return *this;
}

sqlite3_stmt* StateStore::statement(Statement which) const {
  sqlite3_stmt*& s = statements_[which];
  if (s == nullptr && sqlite3_prepare_v3(db_, kSql[which], -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) != SQLITE_OK) {
    s = nullptr;
    throw StateStoreError(std::string("prepare '") + kSql[which] + "': " + sqlite3_errmsg(db_));
  }
  return s;
}

void StateStore::run(Statement which) const {
  const Use s(statement(which));
  if (sqlite3_step(s.get()) != SQLITE_DONE) {
    throw StateStoreError(std::string("'") + kSql[which] + "': " + sqlite3_errmsg(db_));
  }
}

std::optional<std::string> StateStore::get(std::string_view ns, std::string_view key) const {
  const Use s(statement(kGet));
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, key);
  const int rc = sqlite3_step(s.get());
  if (rc == SQLITE_DONE) return std::nullopt;
  if (rc != SQLITE_ROW) throw StateStoreError(std::string("get: ") + sqlite3_errmsg(db_));
  const auto* data = static_cast<const char*>(sqlite3_column_blob(s.get(), 0));
  return std::string(data ? data : "", static_cast<std::size_t>(sqlite3_column_bytes(s.get(), 0)));
}

void StateStore::put(std::string_view ns, std::string_view key, std::string_view value) {
  const Use s(statement(kPut));
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, key);
  if (sqlite3_bind_blob(s.get(), 3, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT) != SQLITE_OK) {
    throw StateStoreError(std::string("bind: ") + sqlite3_errmsg(db_));
  }
  step_done(db_, s.get());
}

void StateStore::erase(std::string_view ns, std::string_view key) {
  const Use s(statement(kErase));
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, key);
  step_done(db_, s.get());
}

std::vector<std::pair<std::string, std::string>> StateStore::list(std::string_view ns) const {
  const Use s(statement(kList));
  bind_text(db_, s.get(), 1, ns);
  std::vector<std::pair<std::string, std::string>> out;
  for (;;) {
    const int rc = sqlite3_step(s.get());
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) throw StateStoreError(std::string("list: ") + sqlite3_errmsg(db_));
    const auto* k = reinterpret_cast<const char*>(sqlite3_column_text(s.get(), 0));
    const auto* v = static_cast<const char*>(sqlite3_column_blob(s.get(), 1));
    out.emplace_back(k ? k : "", std::string(v ? v : "", static_cast<std::size_t>(sqlite3_column_bytes(s.get(), 1))));
  }
  return out;
}

void StateStore::quarantine(std::string_view ns, std::string_view key, std::string_view reason) {
  transaction([&] {
    for (const char* sql : {"INSERT INTO quarantine (ns, key, value, reason) SELECT ns, key, value, ?3 FROM kv"
                            " WHERE ns = ?1 AND key = ?2",
                            "DELETE FROM kv WHERE ns = ?1 AND key = ?2"}) {
      sqlite3_stmt* raw = nullptr;
      if (sqlite3_prepare_v2(db_, sql, -1, &raw, nullptr) != SQLITE_OK) {
        throw StateStoreError(std::string("prepare '") + sql + "': " + sqlite3_errmsg(db_));
      }
      const std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> s(raw, sqlite3_finalize);
      bind_text(db_, s.get(), 1, ns);
      bind_text(db_, s.get(), 2, key);
      if (std::string_view(sql).find("?3") != std::string_view::npos) bind_text(db_, s.get(), 3, reason);
      step_done(db_, s.get());
    }
  });
}

std::vector<std::pair<std::string, std::string>> StateStore::quarantined(std::string_view ns) const {
  sqlite3_stmt* raw = nullptr;
  const char* sql = "SELECT key, reason FROM quarantine WHERE ns = ?1 ORDER BY rowid";
  if (sqlite3_prepare_v2(db_, sql, -1, &raw, nullptr) != SQLITE_OK) {
    throw StateStoreError(std::string("prepare '") + sql + "': " + sqlite3_errmsg(db_));
  }
  const std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> s(raw, sqlite3_finalize);
  bind_text(db_, s.get(), 1, ns);
  std::vector<std::pair<std::string, std::string>> out;
  for (;;) {
    const int rc = sqlite3_step(s.get());
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) throw StateStoreError(std::string("quarantined: ") + sqlite3_errmsg(db_));
    const auto* k = reinterpret_cast<const char*>(sqlite3_column_text(s.get(), 0));
    const auto* r = reinterpret_cast<const char*>(sqlite3_column_text(s.get(), 1));
    out.emplace_back(k ? k : "", r ? r : "");
  }
  return out;
}

bool StateStore::processed(std::string_view ns, std::string_view actuator, uint64_t test_id) const {
  const Use s(statement(kProcessed));
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, actuator);
  sqlite3_bind_int64(s.get(), 3, static_cast<sqlite3_int64>(test_id));
  const int rc = sqlite3_step(s.get());
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) throw StateStoreError(std::string("processed: ") + sqlite3_errmsg(db_));
  return false;
}

void StateStore::mark_processed(std::string_view ns, std::string_view actuator, uint64_t test_id) {
  const Use s(statement(kMarkProcessed));
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, actuator);
  sqlite3_bind_int64(s.get(), 3, static_cast<sqlite3_int64>(test_id));
  step_done(db_, s.get());
}

void StateStore::prune_processed(std::string_view ns, std::string_view actuator, std::size_t keep) {
  if (keep == 0) return;
  const Use s(statement(kPruneProcessed));
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, actuator);
  sqlite3_bind_int64(s.get(), 3, static_cast<sqlite3_int64>(keep - 1));
  step_done(db_, s.get());
}

void StateStore::transaction(const std::function<void()>& fn) {
  run(kBegin);
  try {
    fn();
  } catch (...) {
    try {
      run(kRollback);
    } catch (const StateStoreError&) {
      // The original error is the one worth reporting.
    }
    throw;
  }
  run(kCommit);
}

}  // namespace phm::state
