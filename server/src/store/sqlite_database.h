// One SQLite connection (the sqlite3 C API), RAII: the database file opened in WAL mode,
// its prepared statements cached and reused, transactions as scope guards, the schema
// version in PRAGMA user_version. Every failure is a StoreError that names the file,
// SQLite's message and its result code, classified into what a caller must tell apart.
//
// sqlite3's own types stay out of this header (forward-declared), so that only
// sqlite_database.cc includes <sqlite3.h>.
//
// Not thread-safe: a SqliteDatabase, its Statements and Transactions are used by one thread
// at a time (SqliteStore serialises them behind its mutex). The connection is opened
// without SQLite's own mutex (SQLITE_OPEN_NOMUTEX) for that reason.
#ifndef PKBARRIER_SERVER_STORE_SQLITE_DATABASE_H_
#define PKBARRIER_SERVER_STORE_SQLITE_DATABASE_H_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace pkbarrier::server::store {

// A failure of the durable store. what(): "<file>: <what was being done>: <SQLite's
// message> (SQLite code <extended code>: <SQLite's text for the code>)".
class StoreError : public std::runtime_error {
 public:
  // What a caller must tell apart; the HTTP layer maps them (full → 503 Retry-After,
  // cannot open / corrupt → a startup error).
  enum class Kind {
    kFull,        // SQLITE_FULL: the disk, or the file's page limit, is full; or the store's
                  // size bound is taken by results no client has read yet (SqliteStore)
    kCannotOpen,  // SQLITE_CANTOPEN, SQLITE_READONLY, SQLITE_PERM: the file or its
                  // directory cannot be opened, created or written
    kCorrupt,     // SQLITE_CORRUPT, SQLITE_NOTADB: the file is damaged or not a database,
                  // or a row holds a value this build cannot read
    kOther,       // anything else (a constraint, a bug, a schema newer than this build)
  };
  // `sqlite_code`: SQLite's extended result code, 0 when the error is the store's own.
  StoreError(Kind kind, int sqlite_code, const std::string& message);
  Kind kind() const noexcept { return kind_; }
  int sqlite_code() const noexcept { return sqlite_code_; }

 private:
  Kind kind_;
  int sqlite_code_;
};

const char* StoreErrorKindToString(StoreError::Kind kind);  // "full", "cannot_open", ...
// The kind of an SQLite result code (primary or extended).
StoreError::Kind StoreErrorKindOfSqliteCode(int sqlite_code);

class SqliteDatabase;

// A cached prepared statement in use: bind its parameters, step through its rows, read
// their columns. Destroying it resets the statement and clears its bindings, so the cache
// hands it out fresh next time. Parameter indexes start at 1, column indexes at 0 (as in
// sqlite3_bind_* and sqlite3_column_*). Borrows the statement and the database: it must
// not outlive them, and one SQL text has one Statement in use at a time.
class Statement {
 public:
  Statement(SqliteDatabase& db, sqlite3_stmt* stmt) : db_(&db), stmt_(stmt) {}
  Statement(Statement&& other) noexcept : db_(other.db_), stmt_(other.stmt_) {
    other.stmt_ = nullptr;
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;
  ~Statement();

  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view text);  // as TEXT
  Statement& Bind(int index, const char* text) { return Bind(index, std::string_view(text)); }
  Statement& BindBlob(int index, std::string_view bytes);
  Statement& BindNull(int index);

  // Runs to the next row: true when one is there to read, false when the statement is done.
  bool Step();
  // Runs a statement that returns no rows (or whose rows are not wanted) to its end.
  void Run();

  bool IsNull(int column) const;
  std::int64_t ColumnInt64(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;  // "" for NULL
  std::string ColumnBlob(int column) const;  // the bytes; "" for NULL

 private:
  SqliteDatabase* db_;
  sqlite3_stmt* stmt_;
};

class SqliteDatabase {
 public:
  // Opens (creating it if missing) the database file at `path`; its directory must exist.
  // Sets journal_mode=WAL (and checks that it took: a directory where the -wal and -shm
  // files cannot be created keeps the old mode, which is an error), synchronous=NORMAL
  // (a commit survives a crash of the process; the last commits before a power loss may
  // not) and a busy timeout of `busy_timeout_ms` milliseconds. Throws StoreError: kind
  // cannot_open for a missing directory, a file or directory that cannot be written (a
  // file SQLite could open only read-only included), corrupt for a file that is not a
  // database.
  explicit SqliteDatabase(std::string path, int busy_timeout_ms = 5000);
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;
  ~SqliteDatabase();  // finalises the cached statements, closes the connection

  const std::string& path() const { return path_; }

  // The cached statement for `sql` (one statement), prepared on first use. `sql` is the
  // cache key: pass a constant text, not one built from values (bind those).
  Statement Prepare(const std::string& sql);
  // Runs `sql` (any number of statements, no parameters, rows discarded): schema changes
  // and pragmas. Not cached.
  void Execute(const std::string& sql);

  // The journal mode as SQLite reports it ("wal" once the constructor returned).
  std::string JournalMode();
  // PRAGMA user_version: the schema version this database is at (0 for a new file).
  int SchemaVersion();
  // Brings the schema to version steps.size(): runs steps[v], steps[v+1], ... from the
  // current version v, each with its version bump in one transaction (a crash between two
  // steps leaves the database at a version it had). Throws StoreError (kind other) when
  // the file is at a version newer than this build knows.
  void Migrate(const std::vector<std::string>& steps);
  // Rows the last INSERT/UPDATE/DELETE changed.
  std::int64_t Changes();

  // The StoreError for SQLite code `code` while doing `what`, with the connection's message.
  StoreError Error(int code, const std::string& what) const;

 private:
  friend class Transaction;
  const std::string path_;
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, sqlite3_stmt*> statements_;  // owned; finalised on close
};

// BEGIN IMMEDIATE (the write lock at once, so a later write in it cannot fail with
// SQLITE_BUSY half-way) for the scope; Commit() commits, leaving the scope without it rolls
// back (when SQLite has not already rolled back itself, as it does after SQLITE_FULL).
// Transactions do not nest.
class Transaction {
 public:
  explicit Transaction(SqliteDatabase& db);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void Commit();

 private:
  SqliteDatabase& db_;
  bool open_ = true;
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_SQLITE_DATABASE_H_
