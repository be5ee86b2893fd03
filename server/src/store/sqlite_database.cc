#include "store/sqlite_database.h"

#include <sqlite3.h>

#include <utility>

namespace pkbarrier::server::store {

StoreError::StoreError(Kind kind, int sqlite_code, const std::string& message)
    : std::runtime_error(message), kind_(kind), sqlite_code_(sqlite_code) {}

const char* StoreErrorKindToString(StoreError::Kind kind) {
  switch (kind) {
    case StoreError::Kind::kFull:
      return "full";
    case StoreError::Kind::kCannotOpen:
      return "cannot_open";
    case StoreError::Kind::kCorrupt:
      return "corrupt";
    case StoreError::Kind::kOther:
      return "other";
  }
  return "other";
}

StoreError::Kind StoreErrorKindOfSqliteCode(int sqlite_code) {
  switch (sqlite_code & 0xff) {  // the primary code of an extended one
    case SQLITE_FULL:
      return StoreError::Kind::kFull;
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
      return StoreError::Kind::kCannotOpen;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return StoreError::Kind::kCorrupt;
    default:
      return StoreError::Kind::kOther;
  }
}

namespace {

std::string ErrorMessage(const std::string& path, const std::string& what,
                         const char* sqlite_message, int code) {
  return path + ": " + what + ": " + (sqlite_message ? sqlite_message : "") + " (SQLite code " +
         std::to_string(code) + ": " + sqlite3_errstr(code) + ")";
}

}  // namespace

// --- Statement ---

Statement::~Statement() {
  if (stmt_ == nullptr) return;
  sqlite3_reset(stmt_);  // its return repeats the last step's error, already reported
  sqlite3_clear_bindings(stmt_);
}

namespace {

// Binding fails only for a bad index or SQLITE_TOOBIG: a bug or an oversized value.
void CheckBind(SqliteDatabase& db, int code, int index) {
  if (code != SQLITE_OK) throw db.Error(code, "binding parameter " + std::to_string(index));
}

}  // namespace

Statement& Statement::Bind(int index, std::int64_t value) {
  CheckBind(*db_, sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  CheckBind(*db_, sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::Bind(int index, std::string_view text) {
  CheckBind(
      *db_,
      sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
      index);
  return *this;
}

Statement& Statement::BindBlob(int index, std::string_view bytes) {
  // A zero-length blob, not NULL, for an empty value (sqlite3_bind_blob64 binds NULL for a
  // null pointer).
  CheckBind(*db_,
            sqlite3_bind_blob64(stmt_, index, bytes.empty() ? "" : bytes.data(), bytes.size(),
                                SQLITE_TRANSIENT),
            index);
  return *this;
}

Statement& Statement::BindNull(int index) {
  CheckBind(*db_, sqlite3_bind_null(stmt_, index), index);
  return *this;
}

bool Statement::Step() {
  const int code = sqlite3_step(stmt_);
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  throw db_->Error(code, std::string("running \"") + sqlite3_sql(stmt_) + "\"");
}

void Statement::Run() {
  while (Step()) {
  }
}

bool Statement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

std::int64_t Statement::ColumnInt64(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

double Statement::ColumnDouble(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::ColumnText(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);  // after the conversion to text
  return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size))
              : std::string();
}

std::string Statement::ColumnBlob(int column) const {
  const void* blob = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  return blob ? std::string(static_cast<const char*>(blob), static_cast<std::size_t>(size))
              : std::string();
}

// --- SqliteDatabase ---

SqliteDatabase::SqliteDatabase(std::string path, int busy_timeout_ms) : path_(std::move(path)) {
  const int code =
      sqlite3_open_v2(path_.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (code != SQLITE_OK) {
    // sqlite3_open_v2 hands out a handle (for its message) even when it fails.
    const std::string message =
        ErrorMessage(path_, "opening the database", db_ ? sqlite3_errmsg(db_) : nullptr, code);
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(StoreErrorKindOfSqliteCode(code), code, message);
  }
  try {
    sqlite3_extended_result_codes(db_, 1);
    // A file SQLite may not write is opened read-only without an error: refuse it here,
    // not at the first write.
    if (sqlite3_db_readonly(db_, "main") == 1) {
      throw StoreError(
          StoreError::Kind::kCannotOpen, SQLITE_READONLY,
          ErrorMessage(path_, "opening the database", "the file is read-only", SQLITE_READONLY));
    }
    sqlite3_busy_timeout(db_, busy_timeout_ms);
    // The first read of the file: a file that is not a database fails here (SQLITE_NOTADB).
    const std::string mode = JournalMode();
    if (mode != "wal") {
      Execute("PRAGMA journal_mode=WAL");
      const std::string now = JournalMode();
      if (now != "wal") {
        throw StoreError(StoreError::Kind::kCannotOpen, SQLITE_CANTOPEN,
                         ErrorMessage(path_, "setting journal_mode=WAL",
                                      ("the journal mode stayed \"" + now +
                                       "\" (can the -wal and -shm files be created beside it?)")
                                          .c_str(),
                                      SQLITE_CANTOPEN));
      }
    }
    Execute("PRAGMA synchronous=NORMAL");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

SqliteDatabase::~SqliteDatabase() {
  for (auto& [sql, stmt] : statements_) sqlite3_finalize(stmt);
  sqlite3_close(db_);  // every statement is finalised: the close is complete
}

StoreError SqliteDatabase::Error(int code, const std::string& what) const {
  return StoreError(StoreErrorKindOfSqliteCode(code), code,
                    ErrorMessage(path_, what, sqlite3_errmsg(db_), code));
}

Statement SqliteDatabase::Prepare(const std::string& sql) {
  auto it = statements_.find(sql);
  if (it == statements_.end()) {
    sqlite3_stmt* stmt = nullptr;
    const int code = sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()),
                                        SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
    if (code != SQLITE_OK) throw Error(code, "preparing \"" + sql + "\"");
    it = statements_.emplace(sql, stmt).first;
  }
  return Statement(*this, it->second);
}

void SqliteDatabase::Execute(const std::string& sql) {
  char* message = nullptr;
  const int code = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (code != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    throw StoreError(StoreErrorKindOfSqliteCode(code), code,
                     ErrorMessage(path_, "running \"" + sql + "\"", text.c_str(), code));
  }
}

std::string SqliteDatabase::JournalMode() {
  Statement query = Prepare("PRAGMA journal_mode");
  return query.Step() ? query.ColumnText(0) : std::string();
}

int SqliteDatabase::SchemaVersion() {
  Statement query = Prepare("PRAGMA user_version");
  return query.Step() ? static_cast<int>(query.ColumnInt64(0)) : 0;
}

void SqliteDatabase::Migrate(const std::vector<std::string>& steps) {
  const int known = static_cast<int>(steps.size());
  const int found = SchemaVersion();
  if (found > known) {
    throw StoreError(StoreError::Kind::kOther, 0,
                     path_ + ": the database is at schema version " + std::to_string(found) +
                         ", newer than this build reads (" + std::to_string(known) +
                         "): a newer pkbarrier wrote it");
  }
  for (int version = found; version < known; ++version) {
    Transaction transaction(*this);
    Execute(steps[static_cast<std::size_t>(version)]);
    Execute("PRAGMA user_version=" + std::to_string(version + 1));  // a pragma takes no parameter
    transaction.Commit();
  }
}

std::int64_t SqliteDatabase::Changes() { return sqlite3_changes64(db_); }

// --- Transaction ---

Transaction::Transaction(SqliteDatabase& db) : db_(db) { db_.Prepare("BEGIN IMMEDIATE").Run(); }

Transaction::~Transaction() {
  if (!open_ || sqlite3_get_autocommit(db_.db_)) return;  // committed, or SQLite rolled back
  sqlite3_stmt* rollback = nullptr;
  // Not through the cache: Prepare may throw, and a destructor must not.
  if (sqlite3_prepare_v2(db_.db_, "ROLLBACK", -1, &rollback, nullptr) == SQLITE_OK)
    sqlite3_step(rollback);
  sqlite3_finalize(rollback);
}

void Transaction::Commit() {
  db_.Prepare("COMMIT").Run();
  open_ = false;
}

}  // namespace pkbarrier::server::store
