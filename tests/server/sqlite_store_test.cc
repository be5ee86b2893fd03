// Tests of the SQLite durable store (server/src/store/): every method's round trip, the
// restart (close and reopen) and the crash of a process (a forked child that dies without
// closing), WAL mode, the errors a caller must tell apart (an unwritable directory, a file
// that is not a database, a full disk), the eviction rule in its stated order, the order a
// restart queues operations again, and concurrent writers. Every database lives in a
// temporary directory under /tmp, removed at the end of its test.
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "support/temp_dir.h"

#include "store/sqlite_database.h"
#include "store/sqlite_store.h"

namespace pkbarrier::server::store {
namespace {

namespace fs = std::filesystem;

// SQLite's primary result codes (sqlite3.h), which the store's errors carry.
constexpr int kSqliteFull = 13;
constexpr int kSqliteNotADatabase = 26;
constexpr std::int64_t kEpochMs = 1700000000000;  // a fixed wall-clock origin, ms since 1970

using TempDir = pkbarrier::testing::TempDir;  // tests/support/temp_dir.h

OperationRecord MakeOperation(std::uint64_t sequence,
                              OperationState state = OperationState::kQueued) {
  const std::string n = std::to_string(sequence);
  OperationRecord record;
  record.id = "op-" + n;
  record.sequence = sequence;
  record.computation_id = "computation-" + n;
  record.result_hash = "hash-" + n;
  record.kind = "endpoints";
  record.request_id = "request-" + n;
  record.request_json =
      R"({"game":{"model":"constant_velocity"},"kind":"endpoints","n":)" + n + "}";
  record.state = state;
  record.create_time_ms = kEpochMs + static_cast<std::int64_t>(sequence);
  return record;
}

ResultRecord MakeResult(const std::string& hash, std::size_t body_bytes,
                        std::int64_t created_ms = kEpochMs) {
  ResultRecord record;
  record.hash = hash;
  record.body = std::string(body_bytes, 'r');
  record.status = Status::kOk;
  record.message = "result " + hash;
  record.created_ms = created_ms;
  return record;
}

void ExpectSameOperation(const OperationRecord& expected, const OperationRecord& actual) {
  EXPECT_EQ(expected.id, actual.id);
  EXPECT_EQ(expected.sequence, actual.sequence);
  EXPECT_EQ(expected.computation_id, actual.computation_id);
  EXPECT_EQ(expected.result_hash, actual.result_hash);
  EXPECT_EQ(expected.kind, actual.kind);
  EXPECT_EQ(expected.request_id, actual.request_id);
  EXPECT_EQ(expected.request_json, actual.request_json);
  EXPECT_EQ(expected.state, actual.state);
  EXPECT_EQ(expected.progress, actual.progress);
  EXPECT_EQ(expected.create_time_ms, actual.create_time_ms);
  EXPECT_EQ(expected.start_time_ms, actual.start_time_ms);
  EXPECT_EQ(expected.end_time_ms, actual.end_time_ms);
  EXPECT_EQ(expected.result_status, actual.result_status);
  EXPECT_EQ(expected.error_json, actual.error_json);
}

void ExpectSameResult(const ResultRecord& expected, const ResultRecord& actual) {
  EXPECT_EQ(expected.hash, actual.hash);
  EXPECT_EQ(expected.body, actual.body);
  EXPECT_EQ(expected.status, actual.status);
  EXPECT_EQ(expected.message, actual.message);
  EXPECT_EQ(expected.created_ms, actual.created_ms);
  EXPECT_EQ(expected.last_read_ms, actual.last_read_ms);
  EXPECT_EQ(expected.held, actual.held);
}

std::vector<std::uint64_t> Sequences(const std::vector<OperationRecord>& records) {
  std::vector<std::uint64_t> sequences;
  for (const auto& record : records) sequences.push_back(record.sequence);
  return sequences;
}

// Runs `open` and returns the StoreError it threw (a test failure when it threw none).
template <typename Open>
StoreError ErrorOf(Open open) {
  try {
    open();
  } catch (const StoreError& error) {
    return error;
  }
  ADD_FAILURE() << "no StoreError was thrown";
  return StoreError(StoreError::Kind::kOther, 0, "none");
}

void ExpectNamesFile(const StoreError& error, const std::string& file) {
  EXPECT_NE(std::string(error.what()).find(file), std::string::npos) << error.what();
}

// Opening a store on `file` throws a StoreError of `kind` whose message names the file.
StoreError ExpectOpenFails(const std::string& file, StoreError::Kind kind) {
  const StoreError error = ErrorOf([&] { SqliteStore store(file); });
  EXPECT_EQ(error.kind(), kind) << error.what();
  ExpectNamesFile(error, file);
  return error;
}

// --- SqliteDatabase ---

TEST(SqliteDatabase, ClassifiesTheCodesACallerMustTellApart) {
  // Primary codes (sqlite3.h) and extended ones built on them.
  EXPECT_EQ(StoreErrorKindOfSqliteCode(13), StoreError::Kind::kFull);        // SQLITE_FULL
  EXPECT_EQ(StoreErrorKindOfSqliteCode(14), StoreError::Kind::kCannotOpen);  // SQLITE_CANTOPEN
  EXPECT_EQ(StoreErrorKindOfSqliteCode(526),
            StoreError::Kind::kCannotOpen);                                 // SQLITE_CANTOPEN_ISDIR
  EXPECT_EQ(StoreErrorKindOfSqliteCode(8), StoreError::Kind::kCannotOpen);  // SQLITE_READONLY
  EXPECT_EQ(StoreErrorKindOfSqliteCode(1032),
            StoreError::Kind::kCannotOpen);  // SQLITE_READONLY_DBMOVED
  EXPECT_EQ(StoreErrorKindOfSqliteCode(3), StoreError::Kind::kCannotOpen);  // SQLITE_PERM
  EXPECT_EQ(StoreErrorKindOfSqliteCode(11), StoreError::Kind::kCorrupt);    // SQLITE_CORRUPT
  EXPECT_EQ(StoreErrorKindOfSqliteCode(26), StoreError::Kind::kCorrupt);    // SQLITE_NOTADB
  EXPECT_EQ(StoreErrorKindOfSqliteCode(5), StoreError::Kind::kOther);       // SQLITE_BUSY
  EXPECT_EQ(StoreErrorKindOfSqliteCode(19), StoreError::Kind::kOther);      // SQLITE_CONSTRAINT
  EXPECT_STREQ(StoreErrorKindToString(StoreError::Kind::kFull), "full");
  EXPECT_STREQ(StoreErrorKindToString(StoreError::Kind::kCannotOpen), "cannot_open");
  EXPECT_STREQ(StoreErrorKindToString(StoreError::Kind::kCorrupt), "corrupt");
  EXPECT_STREQ(StoreErrorKindToString(StoreError::Kind::kOther), "other");
}

TEST(SqliteDatabase, OpensInWalModeAndMigratesItsSchemaOnce) {
  TempDir dir;
  const std::string file = dir.File("db.sqlite");
  {
    SqliteDatabase db(file);
    EXPECT_EQ(db.JournalMode(), "wal");
    EXPECT_EQ(db.SchemaVersion(), 0);
    db.Migrate(
        {"CREATE TABLE a (x INTEGER)", "CREATE TABLE b (y INTEGER); INSERT INTO b VALUES (7)"});
    EXPECT_EQ(db.SchemaVersion(), 2);
  }
  SqliteDatabase db(file);
  db.Migrate(
      {"CREATE TABLE a (x INTEGER)", "CREATE TABLE b (y INTEGER); INSERT INTO b VALUES (7)"});
  Statement count = db.Prepare("SELECT COUNT(*) FROM b");
  ASSERT_TRUE(count.Step());
  EXPECT_EQ(count.ColumnInt64(0), 1) << "a step already applied ran again";
}

TEST(SqliteDatabase, RefusesASchemaNewerThanItKnows) {
  TempDir dir;
  const std::string file = dir.File("db.sqlite");
  SqliteDatabase(file).Migrate({"CREATE TABLE a (x)", "CREATE TABLE b (x)"});
  SqliteDatabase db(file);
  const StoreError error = ErrorOf([&] { db.Migrate({"CREATE TABLE a (x)"}); });
  EXPECT_EQ(error.kind(), StoreError::Kind::kOther);
  EXPECT_NE(std::string(error.what()).find("schema version 2"), std::string::npos) << error.what();
}

TEST(SqliteDatabase, CachedStatementsComeBackResetWithNoBindings) {
  TempDir dir;
  SqliteDatabase db(dir.File("db.sqlite"));
  db.Execute("CREATE TABLE t (n INTEGER, s TEXT, b BLOB, d REAL)");
  for (std::int64_t n = 1; n <= 3; ++n) {
    db.Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)")
        .Bind(1, n)
        .Bind(2, "text")
        .BindBlob(3, std::string("a\0b", 3))
        .Bind(4, 0.5)
        .Run();
  }
  {
    Statement first = db.Prepare("SELECT n, s, b, d FROM t ORDER BY n");
    ASSERT_TRUE(first.Step());  // left after one row of three
    EXPECT_EQ(first.ColumnInt64(0), 1);
    EXPECT_EQ(first.ColumnText(1), "text");
    EXPECT_EQ(first.ColumnBlob(2), std::string("a\0b", 3));
    EXPECT_EQ(first.ColumnDouble(3), 0.5);
  }
  Statement again = db.Prepare("SELECT n, s, b, d FROM t ORDER BY n");
  ASSERT_TRUE(again.Step());
  EXPECT_EQ(again.ColumnInt64(0), 1) << "the cached statement was not reset";
  { Statement insert = db.Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)"); }
  // The last insert's bindings were cleared: an unbound parameter is NULL.
  db.Prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)").Bind(1, std::int64_t{4}).Run();
  Statement last = db.Prepare("SELECT s IS NULL, b IS NULL FROM t WHERE n = 4");
  ASSERT_TRUE(last.Step());
  EXPECT_EQ(last.ColumnInt64(0), 1);
  EXPECT_EQ(last.ColumnInt64(1), 1);
}

TEST(SqliteDatabase, ATransactionLeftWithoutCommitRollsBack) {
  TempDir dir;
  SqliteDatabase db(dir.File("db.sqlite"));
  db.Execute("CREATE TABLE t (n INTEGER)");
  {
    Transaction transaction(db);
    db.Prepare("INSERT INTO t VALUES (1)").Run();
  }
  {
    Transaction transaction(db);
    db.Prepare("INSERT INTO t VALUES (2)").Run();
    transaction.Commit();
  }
  Statement rows = db.Prepare("SELECT GROUP_CONCAT(n) FROM t");
  ASSERT_TRUE(rows.Step());
  EXPECT_EQ(rows.ColumnText(0), "2");
}

TEST(SqliteDatabase, AFullDiskIsKindFullAndNamesTheFile) {
  TempDir dir;
  const std::string file = dir.File("db.sqlite");
  SqliteDatabase db(file);
  db.Execute("CREATE TABLE t (b BLOB)");
  db.Execute("PRAGMA max_page_count=8");
  const StoreError error = ErrorOf([&] {
    for (int i = 0; i < 100; ++i)
      db.Prepare("INSERT INTO t VALUES (?1)").BindBlob(1, std::string(4096, 'x')).Run();
  });
  EXPECT_EQ(error.kind(), StoreError::Kind::kFull);
  EXPECT_EQ(error.sqlite_code() & 0xff, kSqliteFull);
  ExpectNamesFile(error, file);
}

// --- SqliteStore: round trips ---

TEST(SqliteStore, OperationsRoundTrip) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  EXPECT_EQ(store.MaxSequence(), 0u);
  EXPECT_FALSE(store.GetOperation("op-1").has_value());

  OperationRecord op = MakeOperation(1);
  store.PutOperation(op);
  ASSERT_TRUE(store.GetOperation("op-1").has_value());
  ExpectSameOperation(op, *store.GetOperation("op-1"));

  op.state = OperationState::kRunning;
  op.progress = 0.25;
  op.start_time_ms = kEpochMs + 10;
  ASSERT_TRUE(store.UpdateOperation(op));
  ExpectSameOperation(op, *store.GetOperation("op-1"));

  op.state = OperationState::kSucceeded;
  op.progress = 1.0;
  op.end_time_ms = kEpochMs + 20;
  op.result_status = Status::kNoSolution;
  ASSERT_TRUE(store.UpdateOperation(op));
  ExpectSameOperation(op, *store.GetOperation("op-1"));

  OperationRecord failed = MakeOperation(2, OperationState::kFailed);
  failed.end_time_ms = kEpochMs + 30;
  failed.error_json = R"({"type":"about:blank","title":"Deadline exceeded","status":504})";
  store.PutOperation(failed);
  ExpectSameOperation(failed, *store.GetOperation("op-2"));

  // The immutable part is not UpdateOperation's to change.
  OperationRecord changed = op;
  changed.kind = "partition";
  changed.request_json = "{}";
  ASSERT_TRUE(store.UpdateOperation(changed));
  ExpectSameOperation(op, *store.GetOperation("op-1"));

  EXPECT_FALSE(store.UpdateOperation(MakeOperation(99)));
  EXPECT_EQ(ErrorOf([&] { store.PutOperation(op); }).kind(), StoreError::Kind::kOther);  // id taken
  OperationRecord same_sequence = MakeOperation(1);
  same_sequence.id = "op-other";
  EXPECT_EQ(ErrorOf([&] { store.PutOperation(same_sequence); }).kind(), StoreError::Kind::kOther);
  EXPECT_EQ(store.MaxSequence(), 2u);
}

TEST(SqliteStore, ListOperationsPagesBySequence) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  for (std::uint64_t sequence : {4, 1, 3, 5, 2}) store.PutOperation(MakeOperation(sequence));
  EXPECT_EQ(Sequences(store.ListOperations(0, 3)), (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(Sequences(store.ListOperations(3, 100)), (std::vector<std::uint64_t>{4, 5}));
  EXPECT_EQ(Sequences(store.ListOperations(5, 100)), (std::vector<std::uint64_t>{}));
  EXPECT_EQ(store.ListOperations(0, static_cast<std::size_t>(-1)).size(), 5u);
  EXPECT_EQ(store.MaxSequence(), 5u);
}

TEST(SqliteStore, UnfinishedIsQueuedAndRunningInSequenceOrder) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  store.PutOperation(MakeOperation(5, OperationState::kRunning));
  store.PutOperation(MakeOperation(2, OperationState::kQueued));
  store.PutOperation(MakeOperation(9, OperationState::kSucceeded));
  store.PutOperation(MakeOperation(3, OperationState::kRunning));
  store.PutOperation(MakeOperation(7, OperationState::kQueued));
  store.PutOperation(MakeOperation(1, OperationState::kFailed));
  store.PutOperation(MakeOperation(4, OperationState::kCancelled));
  EXPECT_EQ(Sequences(store.Unfinished()), (std::vector<std::uint64_t>{2, 3, 5, 7}));

  OperationRecord finished = MakeOperation(3, OperationState::kSucceeded);
  finished.end_time_ms = kEpochMs;
  ASSERT_TRUE(store.UpdateOperation(finished));
  EXPECT_EQ(Sequences(store.Unfinished()), (std::vector<std::uint64_t>{2, 5, 7}));
}

TEST(SqliteStore, EraseOperationsDoneBeforeKeepsTheRecentAndTheUnfinished) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  const OperationState done_states[] = {OperationState::kSucceeded, OperationState::kFailed,
                                        OperationState::kCancelled};
  for (std::uint64_t sequence = 1; sequence <= 3; ++sequence) {
    OperationRecord op = MakeOperation(sequence, done_states[sequence - 1]);
    op.end_time_ms = kEpochMs + 100 * static_cast<std::int64_t>(sequence);  // 100, 200, 300
    store.PutOperation(op);
  }
  store.PutOperation(MakeOperation(4, OperationState::kRunning));
  store.PutOperation(MakeOperation(5, OperationState::kQueued));
  EXPECT_EQ(store.EraseOperationsDoneBefore(kEpochMs + 250), 2u);
  EXPECT_EQ(Sequences(store.ListOperations(0, 100)), (std::vector<std::uint64_t>{3, 4, 5}));
  EXPECT_EQ(store.EraseOperationsDoneBefore(kEpochMs + 250), 0u);
  EXPECT_EQ(store.EraseOperationsDoneBefore(kEpochMs + 1000000), 1u);
  EXPECT_EQ(Sequences(store.ListOperations(0, 100)), (std::vector<std::uint64_t>{4, 5}));
}

TEST(SqliteStore, ResultsRoundTrip) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  EXPECT_FALSE(store.GetResult("h1").has_value());
  ResultRecord result = MakeResult("h1", 100);
  result.body = R"({"status":"no_solution","message":"no singular arc","points":[]})";
  result.status = Status::kNoSolution;
  result.message = "no singular arc";
  ASSERT_TRUE(store.PutResult(result));
  ExpectSameResult(result, *store.GetResult("h1"));
  EXPECT_TRUE(store.GetResult("h1")->held) << "GetResult is not a read";

  ResultRecord again = MakeResult("h1", 5);
  EXPECT_FALSE(store.PutResult(again)) << "a stored hash is the same result";
  ExpectSameResult(result, *store.GetResult("h1"));

  ASSERT_TRUE(store.MarkRead("h1", kEpochMs + 50));
  result.held = false;
  result.last_read_ms = kEpochMs + 50;
  ExpectSameResult(result, *store.GetResult("h1"));
  EXPECT_FALSE(store.MarkRead("missing", kEpochMs));

  ASSERT_TRUE(store.PutResult(MakeResult("h2", 40)));
  EXPECT_EQ(store.ResultBytes(), result.body.size() + 40);
}

TEST(SqliteStore, IntermediatesRoundTrip) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  const std::string key = IntermediateKey("h1", "endpoints");
  EXPECT_EQ(key, "h1/endpoints");
  EXPECT_FALSE(store.GetIntermediate(key, kEpochMs).has_value());

  const std::string blob("\x00\x01\xff binary \x00", 12);
  ASSERT_TRUE(store.PutIntermediate(key, blob, kEpochMs));
  EXPECT_EQ(store.GetIntermediate(key, kEpochMs + 1), blob);
  EXPECT_EQ(store.IntermediateBytes(), blob.size());

  ASSERT_TRUE(store.PutIntermediate(key, "replaced", kEpochMs + 2));
  EXPECT_EQ(store.GetIntermediate(key, kEpochMs + 3), std::string("replaced"));
  ASSERT_TRUE(store.PutIntermediate(IntermediateKey("h1", "dispersal"), "", kEpochMs + 4));
  EXPECT_EQ(store.GetIntermediate(IntermediateKey("h1", "dispersal"), kEpochMs + 5), std::string());
  EXPECT_EQ(store.IntermediateBytes(), 8u);

  EXPECT_TRUE(store.EraseIntermediate(key));
  EXPECT_FALSE(store.EraseIntermediate(key));
  EXPECT_FALSE(store.GetIntermediate(key, kEpochMs).has_value());
  EXPECT_EQ(store.IntermediateBytes(), 0u);
}

// --- durability ---

TEST(SqliteStore, ReopeningTheFileKeepsEveryRow) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  std::vector<OperationRecord> ops;
  {
    SqliteStore store(file);
    for (std::uint64_t sequence = 1; sequence <= 20; ++sequence) {
      ops.push_back(MakeOperation(
          sequence, sequence % 2 ? OperationState::kQueued : OperationState::kSucceeded));
      if (sequence % 2 == 0) ops.back().result_status = Status::kOk;
      store.PutOperation(ops.back());
      ASSERT_TRUE(store.PutResult(MakeResult("hash-" + std::to_string(sequence), 10 + sequence)));
    }
    ASSERT_TRUE(store.MarkRead("hash-3", kEpochMs + 3));
    ASSERT_TRUE(store.PutIntermediate(IntermediateKey("hash-1", "endpoints"), "blob", kEpochMs));
  }
  SqliteStore store(file);
  EXPECT_EQ(store.MaxSequence(), 20u);
  const auto listed = store.ListOperations(0, 100);
  ASSERT_EQ(listed.size(), ops.size());
  for (std::size_t i = 0; i < ops.size(); ++i) ExpectSameOperation(ops[i], listed[i]);
  EXPECT_EQ(Sequences(store.Unfinished()).size(), 10u);
  std::uint64_t bytes = 0;
  for (std::uint64_t sequence = 1; sequence <= 20; ++sequence) {
    const auto result = store.GetResult("hash-" + std::to_string(sequence));
    ASSERT_TRUE(result.has_value()) << sequence;
    EXPECT_EQ(result->body.size(), 10 + sequence);
    EXPECT_EQ(result->held, sequence != 3);
    bytes += 10 + sequence;
  }
  EXPECT_EQ(store.ResultBytes(), bytes) << "the byte counts are summed again on open";
  EXPECT_EQ(store.GetIntermediate(IntermediateKey("hash-1", "endpoints"), kEpochMs),
            std::string("blob"));
  EXPECT_EQ(store.IntermediateBytes(), 4u);
}

TEST(SqliteStore, TheFileIsInWalMode) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  SqliteStore store(file);
  store.PutOperation(MakeOperation(1));
  EXPECT_TRUE(fs::exists(file + "-wal")) << "no write-ahead log beside the database";
  // The file header's read and write format versions (bytes 18 and 19) are 2 in WAL mode.
  std::ifstream in(file, std::ios::binary);
  char header[20] = {};
  ASSERT_TRUE(in.read(header, sizeof header));
  EXPECT_EQ(header[18], 2);
  EXPECT_EQ(header[19], 2);
}

// How a forked writer ends without closing its store.
enum class ChildEnd { kExit, kKillItself, kKilledMidWrite };

// Forks a child that opens `file` and, for i = 1, 2, ..., writes operation i and result
// hash-i (two commits), then writes i to a pipe: each number the parent reads names rows
// that are committed. The child ends as `end` says once it wrote `rows` (kExit,
// kKillItself); with kKilledMidWrite it writes on until the parent kills it after `rows`.
// Returns the numbers the parent read.
std::set<std::uint64_t> RunDyingWriter(const std::string& file, ChildEnd end, std::uint64_t rows) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error("fork failed");
  if (child == 0) {
    ::close(fds[0]);
    try {
      auto* store = new SqliteStore(file);  // never destroyed: the connection is not closed
      for (std::uint64_t i = 1;; ++i) {
        store->PutOperation(MakeOperation(i));
        store->PutResult(MakeResult("hash-" + std::to_string(i), 64));
        if (::write(fds[1], &i, sizeof i) != static_cast<ssize_t>(sizeof i)) ::_exit(4);
        if (i == rows && end == ChildEnd::kExit) ::_exit(0);
        if (i == rows && end == ChildEnd::kKillItself) ::kill(::getpid(), SIGKILL);
      }
    } catch (...) {
      ::_exit(3);
    }
  }
  ::close(fds[1]);
  std::set<std::uint64_t> committed;
  std::uint64_t i = 0;
  while (::read(fds[0], &i, sizeof i) == static_cast<ssize_t>(sizeof i)) {
    committed.insert(i);
    if (end == ChildEnd::kKilledMidWrite && committed.size() == rows) ::kill(child, SIGKILL);
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  if (end == ChildEnd::kExit) {
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  } else {
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
  }
  return committed;
}

void ExpectEveryCommittedRow(const std::string& file, const std::set<std::uint64_t>& committed) {
  SqliteStore store(file);
  for (std::uint64_t i : committed) {
    const auto op = store.GetOperation("op-" + std::to_string(i));
    ASSERT_TRUE(op.has_value()) << "operation " << i << " was committed and is gone";
    ExpectSameOperation(MakeOperation(i), *op);
    const auto result = store.GetResult("hash-" + std::to_string(i));
    ASSERT_TRUE(result.has_value()) << "result " << i << " was committed and is gone";
    EXPECT_EQ(result->body, std::string(64, 'r'));
  }
  // A write in flight at the kill is either whole or absent, never half there.
  EXPECT_GE(store.MaxSequence(), *committed.rbegin());
  EXPECT_LE(store.MaxSequence(), *committed.rbegin() + 1);
  EXPECT_EQ(store.Unfinished().size(), store.MaxSequence());
}

class SqliteStoreCrash : public ::testing::TestWithParam<ChildEnd> {};

TEST_P(SqliteStoreCrash, EveryCommittedRowSurvivesAndTheFileOpens) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  constexpr std::uint64_t kRows = 100;
  const auto committed = RunDyingWriter(file, GetParam(), kRows);
  if (GetParam() == ChildEnd::kKilledMidWrite) {
    ASSERT_GE(committed.size(), kRows);
  } else {
    ASSERT_EQ(committed.size(), kRows);
  }
  ExpectEveryCommittedRow(file, committed);
}

const char* ChildEndToString(ChildEnd end) {
  switch (end) {
    case ChildEnd::kExit:
      return "ExitsWithoutClosing";
    case ChildEnd::kKillItself:
      return "KillsItself";
    case ChildEnd::kKilledMidWrite:
      return "KilledMidWrite";
  }
  return "Unknown";
}
void PrintTo(ChildEnd end, std::ostream* out) { *out << ChildEndToString(end); }
std::string ChildEndName(const ::testing::TestParamInfo<ChildEnd>& end) {
  return ChildEndToString(end.param);
}

INSTANTIATE_TEST_SUITE_P(Writers, SqliteStoreCrash,
                         ::testing::Values(ChildEnd::kExit, ChildEnd::kKillItself,
                                           ChildEnd::kKilledMidWrite),
                         ChildEndName);

// --- errors ---

// Takes write permission from `locked` (chmod to `mode`) and expects opening the store
// `file` to fail as cannot_open. Root ignores mode bits (access() says so): it skips then.
void ExpectCannotOpenOnceReadOnly(const std::string& locked, mode_t mode, const std::string& file) {
  ASSERT_EQ(::chmod(locked.c_str(), mode), 0);
  if (::access(locked.c_str(), W_OK) == 0)
    GTEST_SKIP() << "running as root: chmod does not stop writes";
  ExpectOpenFails(file, StoreError::Kind::kCannotOpen);
}

TEST(SqliteStoreErrors, AnUnwritableDirectoryIsCannotOpen) {
  TempDir dir;
  const std::string locked = dir.File("locked");
  ASSERT_EQ(::mkdir(locked.c_str(), 0700), 0);
  ExpectCannotOpenOnceReadOnly(locked, 0500, locked + "/store.db");
}

TEST(SqliteStoreErrors, AStoreWhoseDirectoryBecameUnwritableIsCannotOpen) {
  TempDir dir;
  const std::string sub = dir.File("data");
  ASSERT_EQ(::mkdir(sub.c_str(), 0700), 0);
  const std::string file = sub + "/store.db";
  { SqliteStore(file).PutOperation(MakeOperation(1)); }
  ExpectCannotOpenOnceReadOnly(sub, 0500, file);
}

TEST(SqliteStoreErrors, AReadOnlyFileIsCannotOpen) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  { SqliteStore(file).PutOperation(MakeOperation(1)); }
  ExpectCannotOpenOnceReadOnly(file, 0400, file);
}

TEST(SqliteStoreErrors, AFileThatIsNotADatabaseIsCorrupt) {
  TempDir dir;
  for (const std::string& text : {std::string("not a database\n"), std::string(8192, 'z')}) {
    const std::string file = dir.File("text-" + std::to_string(text.size()));
    std::ofstream(file) << text;
    const StoreError error = ExpectOpenFails(file, StoreError::Kind::kCorrupt);
    EXPECT_EQ(error.sqlite_code() & 0xff, kSqliteNotADatabase) << error.what();
  }
}

TEST(SqliteStoreErrors, AMissingDirectoryIsCannotOpen) {
  TempDir dir;
  const std::string file = dir.File("absent/store.db");
  ExpectOpenFails(file, StoreError::Kind::kCannotOpen);
}

TEST(SqliteStoreErrors, ASchemaFromANewerBuildIsRefused) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  { SqliteStore store(file); }
  SqliteDatabase(file).Execute("PRAGMA user_version=99");
  const StoreError error = ExpectOpenFails(file, StoreError::Kind::kOther);
  EXPECT_NE(std::string(error.what()).find("99"), std::string::npos) << error.what();
}

TEST(SqliteStoreErrors, AFullDiskIsKindFullAndLosesNoCommittedRow) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  SqliteStore::Options options;
  options.max_page_count = 64;  // 256 KiB
  std::vector<std::string> stored;
  {
    SqliteStore store(file, options);
    const StoreError error = ErrorOf([&] {
      for (int i = 0; i < 1000; ++i) {
        const std::string hash = "hash-" + std::to_string(i);
        store.PutResult(MakeResult(hash, 16 * 1024));
        stored.push_back(hash);
      }
    });
    EXPECT_EQ(error.kind(), StoreError::Kind::kFull) << error.what();
    EXPECT_EQ(error.sqlite_code() & 0xff, kSqliteFull) << error.what();
    ExpectNamesFile(error, file);
    ASSERT_FALSE(stored.empty());
    // The failed write left nothing behind; the committed ones are there and counted.
    EXPECT_FALSE(store.GetResult("hash-" + std::to_string(stored.size())).has_value());
    for (const auto& hash : stored) EXPECT_TRUE(store.GetResult(hash).has_value()) << hash;
    EXPECT_EQ(store.ResultBytes(), stored.size() * 16 * 1024);
  }
  // With room again (the page cap is the connection's), the same file takes writes.
  SqliteStore roomier(file);
  EXPECT_EQ(roomier.ResultBytes(), stored.size() * 16 * 1024);
  EXPECT_TRUE(roomier.PutResult(MakeResult("after", 16 * 1024)));
  EXPECT_TRUE(roomier.MarkRead(stored.front(), kEpochMs + 1));
}

// --- the size bound ---

TEST(SqliteStoreEviction, IntermediatesGoFirstThenReadResultsNeverHeldOnes) {
  TempDir dir;
  SqliteStore::Options options;
  options.max_bytes = 1000;
  SqliteStore store(dir.File("store.db"), options);
  const auto present = [&](const std::string& hash) { return store.GetResult(hash).has_value(); };

  ASSERT_TRUE(store.PutResult(MakeResult("R1", 200)));
  ASSERT_TRUE(store.PutResult(MakeResult("R2", 200)));
  ASSERT_TRUE(store.PutResult(MakeResult("R3", 200)));
  ASSERT_TRUE(store.PutIntermediate("I1", std::string(100, 'i'), 10));
  ASSERT_TRUE(store.PutIntermediate("I2", std::string(100, 'i'), 20));
  ASSERT_TRUE(store.MarkRead("R2", 30));
  ASSERT_TRUE(store.MarkRead("R3", 40));
  ASSERT_TRUE(store.GetIntermediate("I1", 50).has_value());  // I1 is now the more recent
  // 800 bytes; R4 takes it to 1000, within the bound: nothing goes.
  ASSERT_TRUE(store.PutResult(MakeResult("R4", 200)));
  EXPECT_EQ(store.ResultBytes() + store.IntermediateBytes(), 1000u);

  // 1150: the least recently used intermediate (I2) goes, then I1; the read results stay.
  ASSERT_TRUE(store.PutResult(MakeResult("R5", 150)));
  EXPECT_FALSE(store.GetIntermediate("I2", 60).has_value());
  EXPECT_FALSE(store.GetIntermediate("I1", 60).has_value());
  EXPECT_TRUE(present("R2") && present("R3"));
  EXPECT_EQ(store.IntermediateBytes(), 0u);
  EXPECT_EQ(store.ResultBytes(), 950u);

  // 1150, no intermediates left: the least recently read result (R2) goes, not R3.
  ASSERT_TRUE(store.PutResult(MakeResult("R6", 200)));
  EXPECT_FALSE(present("R2"));
  EXPECT_TRUE(present("R3"));
  EXPECT_EQ(store.ResultBytes(), 950u);

  // Held: R1 R4 R5 R6 = 750; R7 brings them to exactly 1000, so R3 goes.
  ASSERT_TRUE(store.PutResult(MakeResult("R7", 250)));
  EXPECT_FALSE(present("R3"));
  EXPECT_EQ(store.ResultBytes(), 1000u);

  // Held results alone would pass the bound: kind full, and nothing is evicted.
  const StoreError error = ErrorOf([&] { store.PutResult(MakeResult("R8", 1)); });
  EXPECT_EQ(error.kind(), StoreError::Kind::kFull);
  ExpectNamesFile(error, store.path());
  EXPECT_FALSE(present("R8"));
  for (const char* hash : {"R1", "R4", "R5", "R6", "R7"}) EXPECT_TRUE(present(hash)) << hash;
  // An intermediate does not fit beside them either: it is not stored.
  EXPECT_FALSE(store.PutIntermediate("I3", "x", 70));
  EXPECT_FALSE(store.GetIntermediate("I3", 70).has_value());

  // Once R1 is read it may go, and R8 fits.
  ASSERT_TRUE(store.MarkRead("R1", 80));
  ASSERT_TRUE(store.PutResult(MakeResult("R8", 1)));
  EXPECT_FALSE(present("R1"));
  EXPECT_EQ(store.ResultBytes(), 801u);
}

TEST(SqliteStoreEviction, AnIntermediateEvictsOlderOnesButNotItself) {
  TempDir dir;
  SqliteStore::Options options;
  options.max_bytes = 300;
  SqliteStore store(dir.File("store.db"), options);
  ASSERT_TRUE(store.PutResult(MakeResult("R1", 100)));
  ASSERT_TRUE(store.MarkRead("R1", 5));
  ASSERT_TRUE(store.PutIntermediate("A", std::string(100, 'a'), 10));
  ASSERT_TRUE(store.PutIntermediate("B", std::string(100, 'b'), 20));
  // C is older than both by its time stamp, yet it is the one being written.
  ASSERT_TRUE(store.PutIntermediate("C", std::string(150, 'c'), 1));
  EXPECT_FALSE(store.GetIntermediate("A", 30).has_value());
  EXPECT_FALSE(store.GetIntermediate("B", 30).has_value());
  EXPECT_TRUE(store.GetIntermediate("C", 30).has_value());
  EXPECT_TRUE(store.GetResult("R1").has_value()) << "intermediates go before read results";
  // Too large for the bound even alone.
  EXPECT_FALSE(store.PutIntermediate("D", std::string(301, 'd'), 40));
  EXPECT_TRUE(store.GetIntermediate("C", 50).has_value());
}

TEST(SqliteStoreEviction, TheBoundHoldsAcrossAReopen) {
  TempDir dir;
  const std::string file = dir.File("store.db");
  SqliteStore::Options options;
  options.max_bytes = 500;
  { SqliteStore(file, options).PutResult(MakeResult("R1", 400)); }
  SqliteStore store(file, options);
  EXPECT_EQ(ErrorOf([&] { store.PutResult(MakeResult("R2", 200)); }).kind(),
            StoreError::Kind::kFull)
      << "the held bytes were not counted again on open";
}

// --- concurrency ---

TEST(SqliteStoreConcurrency, FourWritersLoseNothing) {
  TempDir dir;
  SqliteStore store(dir.File("store.db"));
  constexpr int kThreads = 4;
  constexpr std::uint64_t kPerThread = 150;
  std::vector<std::thread> writers;
  for (int t = 0; t < kThreads; ++t) {
    writers.emplace_back([&store, t] {
      for (std::uint64_t i = 0; i < kPerThread; ++i) {
        const std::uint64_t sequence = static_cast<std::uint64_t>(t) * kPerThread + i + 1;
        OperationRecord op = MakeOperation(sequence);
        store.PutOperation(op);
        op.state = OperationState::kSucceeded;
        op.end_time_ms = kEpochMs;
        op.result_status = Status::kOk;
        store.UpdateOperation(op);
        store.PutResult(MakeResult("hash-" + std::to_string(sequence), 10));
        store.PutIntermediate(IntermediateKey("hash-" + std::to_string(sequence), "endpoints"),
                              "blob", kEpochMs);
        store.ListOperations(sequence > 10 ? sequence - 10 : 0, 5);  // readers among the writers
      }
    });
  }
  for (auto& writer : writers) writer.join();
  constexpr std::uint64_t kTotal = kThreads * kPerThread;
  const auto all = store.ListOperations(0, 10 * kTotal);
  ASSERT_EQ(all.size(), kTotal);
  for (std::uint64_t i = 0; i < kTotal; ++i) {
    EXPECT_EQ(all[i].sequence, i + 1);
    EXPECT_EQ(all[i].state, OperationState::kSucceeded);
    EXPECT_TRUE(store.GetResult("hash-" + std::to_string(i + 1)).has_value());
  }
  EXPECT_TRUE(store.Unfinished().empty());
  EXPECT_EQ(store.MaxSequence(), kTotal);
  EXPECT_EQ(store.ResultBytes(), 10 * kTotal);
  EXPECT_EQ(store.IntermediateBytes(), 4 * kTotal);
}

}  // namespace
}  // namespace pkbarrier::server::store
