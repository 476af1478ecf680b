// state_store.cpp: SQLite implementation of StateStore (see state_store.hpp).
#include "phm/common/state_store.hpp"

#include <sqlite3.h>

#include <memory>

namespace phm::state {

namespace {

struct StmtDeleter {
  void operator()(sqlite3_stmt* s) const noexcept { sqlite3_finalize(s); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtDeleter>;

Stmt prepare(sqlite3* db, const char* sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK) {
    throw StateStoreError(std::string("prepare '") + sql + "': " + sqlite3_errmsg(db));
  }
  return Stmt(raw);
}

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
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StateStoreError("cannot open state store '" + file.string() + "': " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec("CREATE TABLE IF NOT EXISTS kv (ns TEXT NOT NULL, key TEXT NOT NULL, value BLOB NOT NULL,"
       " PRIMARY KEY (ns, key)) WITHOUT ROWID");
  exec("CREATE TABLE IF NOT EXISTS processed (ns TEXT NOT NULL, actuator TEXT NOT NULL, test_id INTEGER NOT NULL,"
       " PRIMARY KEY (ns, actuator, test_id)) WITHOUT ROWID");
}

StateStore::~StateStore() {
  if (db_ != nullptr) sqlite3_close(db_);
}

StateStore::StateStore(StateStore&& other) noexcept : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}

StateStore& StateStore::operator=(StateStore&& other) noexcept {
  std::swap(path_, other.path_);
  std::swap(db_, other.db_);
  return *this;
}

void StateStore::exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StateStoreError(std::string("'") + sql + "': " + msg);
  }
}

std::optional<std::string> StateStore::get(std::string_view ns, std::string_view key) const {
  Stmt s = prepare(db_, "SELECT value FROM kv WHERE ns = ?1 AND key = ?2");
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, key);
  const int rc = sqlite3_step(s.get());
  if (rc == SQLITE_DONE) return std::nullopt;
  if (rc != SQLITE_ROW) throw StateStoreError(std::string("get: ") + sqlite3_errmsg(db_));
  const auto* data = static_cast<const char*>(sqlite3_column_blob(s.get(), 0));
  return std::string(data ? data : "", static_cast<std::size_t>(sqlite3_column_bytes(s.get(), 0)));
}

void StateStore::put(std::string_view ns, std::string_view key, std::string_view value) {
  Stmt s = prepare(db_, "INSERT INTO kv (ns, key, value) VALUES (?1, ?2, ?3)"
                        " ON CONFLICT (ns, key) DO UPDATE SET value = excluded.value");
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, key);
  if (sqlite3_bind_blob(s.get(), 3, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT) != SQLITE_OK) {
    throw StateStoreError(std::string("bind: ") + sqlite3_errmsg(db_));
  }
  step_done(db_, s.get());
}

void StateStore::erase(std::string_view ns, std::string_view key) {
  Stmt s = prepare(db_, "DELETE FROM kv WHERE ns = ?1 AND key = ?2");
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, key);
  step_done(db_, s.get());
}

std::vector<std::pair<std::string, std::string>> StateStore::list(std::string_view ns) const {
  Stmt s = prepare(db_, "SELECT key, value FROM kv WHERE ns = ?1 ORDER BY key");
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

bool StateStore::processed(std::string_view ns, std::string_view actuator, uint64_t test_id) const {
  Stmt s = prepare(db_, "SELECT 1 FROM processed WHERE ns = ?1 AND actuator = ?2 AND test_id = ?3");
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, actuator);
  sqlite3_bind_int64(s.get(), 3, static_cast<sqlite3_int64>(test_id));
  const int rc = sqlite3_step(s.get());
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) throw StateStoreError(std::string("processed: ") + sqlite3_errmsg(db_));
  return false;
}

void StateStore::mark_processed(std::string_view ns, std::string_view actuator, uint64_t test_id) {
  Stmt s = prepare(db_, "INSERT OR IGNORE INTO processed (ns, actuator, test_id) VALUES (?1, ?2, ?3)");
  bind_text(db_, s.get(), 1, ns);
  bind_text(db_, s.get(), 2, actuator);
  sqlite3_bind_int64(s.get(), 3, static_cast<sqlite3_int64>(test_id));
  step_done(db_, s.get());
}

void StateStore::transaction(const std::function<void()>& fn) {
  exec("BEGIN IMMEDIATE");
  try {
    fn();
  } catch (...) {
    try {
      exec("ROLLBACK");
    } catch (const StateStoreError&) {
      // The original error is the one worth reporting.
    }
    throw;
  }
  exec("COMMIT");
}

}  // namespace phm::state
