#include "store/sqlite_store.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace pkbarrier::server::store {

namespace {

// The schema, one migration step per version: kSchemaSteps[v] takes a database at version
// v to v + 1. A later version appends a step; a step once released never changes.
const std::vector<std::string> kSchemaSteps = {
    // 0 -> 1: the three tables.
    "CREATE TABLE operations ("
    "  id TEXT PRIMARY KEY NOT NULL,"
    "  sequence INTEGER NOT NULL UNIQUE,"
    "  computation_id TEXT NOT NULL,"
    "  result_hash TEXT NOT NULL,"
    "  kind TEXT NOT NULL,"
    "  request_id TEXT NOT NULL,"
    "  request_json TEXT NOT NULL,"
    "  state TEXT NOT NULL,"
    "  progress REAL NOT NULL,"
    "  create_time_ms INTEGER NOT NULL,"
    "  start_time_ms INTEGER,"
    "  end_time_ms INTEGER,"
    "  result_status TEXT,"
    "  error TEXT);"
    "CREATE INDEX operations_by_state ON operations(state, sequence);"
    "CREATE INDEX operations_by_end_time ON operations(end_time_ms);"
    "CREATE TABLE results ("
    "  hash TEXT PRIMARY KEY NOT NULL,"
    "  body BLOB NOT NULL,"
    "  status TEXT NOT NULL,"
    "  message TEXT NOT NULL,"
    "  bytes INTEGER NOT NULL,"
    "  created_ms INTEGER NOT NULL,"
    "  last_read_ms INTEGER NOT NULL,"
    "  held INTEGER NOT NULL);"
    "CREATE INDEX results_by_read ON results(held, last_read_ms, hash);"
    "CREATE TABLE intermediates ("
    "  key TEXT PRIMARY KEY NOT NULL,"
    "  blob BLOB NOT NULL,"
    "  bytes INTEGER NOT NULL,"
    "  last_used_ms INTEGER NOT NULL);"
    "CREATE INDEX intermediates_by_use ON intermediates(last_used_ms, key);",
    // 1 -> 2: who submitted each operation (only that token may cancel it); "" for those
    // stored before, or without tokens.
    "ALTER TABLE operations ADD COLUMN owner TEXT NOT NULL DEFAULT '';",
};

// The columns OperationFromRow reads, in its order.
const std::string kOperationColumns =
    "id, sequence, computation_id, result_hash, kind, request_id, request_json, state, progress, "
    "create_time_ms, start_time_ms, end_time_ms, result_status, error, owner";

constexpr OperationState kAllOperationStates[] = {
    OperationState::kQueued, OperationState::kRunning, OperationState::kSucceeded,
    OperationState::kFailed, OperationState::kCancelled};

StoreError UnreadableValue(const std::string& path, const std::string& what,
                           const std::string& value) {
  return StoreError(StoreError::Kind::kCorrupt, 0,
                    path + ": " + what + " \"" + value + "\" is not one this build knows");
}

OperationState OperationStateFromText(const std::string& path, const std::string& text) {
  for (OperationState state : kAllOperationStates) {
    if (text == OperationStateToString(state)) return state;
  }
  throw UnreadableValue(path, "the operation state", text);
}

Status StatusFromText(const std::string& path, const std::string& text) {
  Status status = Status::kOk;
  if (!StringToStatus(text, &status)) throw UnreadableValue(path, "the result status", text);
  return status;
}

void BindOptional(Statement& statement, int index, const std::optional<std::int64_t>& value) {
  if (value) {
    statement.Bind(index, *value);
  } else {
    statement.BindNull(index);
  }
}

void BindOptional(Statement& statement, int index, const std::optional<std::string>& value) {
  if (value) {
    statement.Bind(index, std::string_view(*value));
  } else {
    statement.BindNull(index);
  }
}

std::optional<std::int64_t> OptionalInt64(const Statement& row, int column) {
  if (row.IsNull(column)) return std::nullopt;
  return row.ColumnInt64(column);
}

std::optional<std::string> OptionalText(const Statement& row, int column) {
  if (row.IsNull(column)) return std::nullopt;
  return row.ColumnText(column);
}

// Binds the mutable part of `record` to parameters 2 to 7: state, progress, start and end
// times, result status, error.
void BindOperationProgress(Statement& statement, const OperationRecord& record) {
  statement.Bind(2, OperationStateToString(record.state)).Bind(3, record.progress);
  BindOptional(statement, 4, record.start_time_ms);
  BindOptional(statement, 5, record.end_time_ms);
  BindOptional(statement, 6,
               record.result_status
                   ? std::optional<std::string>(StatusToString(*record.result_status))
                   : std::nullopt);
  BindOptional(statement, 7, record.error_json);
}

OperationRecord OperationFromRow(const std::string& path, const Statement& row) {
  OperationRecord record;
  record.id = row.ColumnText(0);
  record.sequence = static_cast<std::uint64_t>(row.ColumnInt64(1));
  record.computation_id = row.ColumnText(2);
  record.result_hash = row.ColumnText(3);
  record.kind = row.ColumnText(4);
  record.request_id = row.ColumnText(5);
  record.request_json = row.ColumnText(6);
  record.state = OperationStateFromText(path, row.ColumnText(7));
  record.progress = row.ColumnDouble(8);
  record.create_time_ms = row.ColumnInt64(9);
  record.start_time_ms = OptionalInt64(row, 10);
  record.end_time_ms = OptionalInt64(row, 11);
  if (!row.IsNull(12)) record.result_status = StatusFromText(path, row.ColumnText(12));
  record.error_json = OptionalText(row, 13);
  record.owner = row.ColumnText(14);
  return record;
}

std::vector<OperationRecord> OperationsFromRows(const std::string& path, Statement& query) {
  std::vector<OperationRecord> records;
  while (query.Step()) records.push_back(OperationFromRow(path, query));
  return records;
}

std::int64_t ClampToInt64(std::uint64_t value) {
  return static_cast<std::int64_t>(
      std::min<std::uint64_t>(value, std::numeric_limits<std::int64_t>::max()));
}

}  // namespace

std::string IntermediateKey(const std::string& result_hash, const std::string& slot) {
  return result_hash + "/" + slot;
}

SqliteStore::SqliteStore(std::string path, Options options)
    : options_(options), db_(std::move(path), options.busy_timeout_ms) {
  if (options_.max_page_count > 0)
    db_.Execute("PRAGMA max_page_count=" + std::to_string(options_.max_page_count));
  db_.Migrate(kSchemaSteps);
  counts_.results = QueryUint64Locked("SELECT TOTAL(bytes) FROM results");
  counts_.held_results = QueryUint64Locked("SELECT TOTAL(bytes) FROM results WHERE held = 1");
  counts_.intermediates = QueryUint64Locked("SELECT TOTAL(bytes) FROM intermediates");
}

std::uint64_t SqliteStore::QueryUint64Locked(const std::string& sql) {
  Statement query = db_.Prepare(sql);
  return query.Step() ? static_cast<std::uint64_t>(query.ColumnInt64(0)) : 0;
}

// --- operations ---

void SqliteStore::PutOperation(const OperationRecord& record) {
  std::lock_guard<std::mutex> lock(mu_);
  // Parameters 2 to 7 are the mutable part, as in UpdateOperation.
  Statement insert = db_.Prepare(
      "INSERT INTO operations (id, state, progress, start_time_ms, end_time_ms, result_status, "
      "error, "
      "sequence, computation_id, result_hash, kind, request_id, request_json, create_time_ms, owner) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)");
  insert.Bind(1, std::string_view(record.id));
  BindOperationProgress(insert, record);
  insert.Bind(8, static_cast<std::int64_t>(record.sequence))
      .Bind(9, std::string_view(record.computation_id))
      .Bind(10, std::string_view(record.result_hash))
      .Bind(11, std::string_view(record.kind))
      .Bind(12, std::string_view(record.request_id))
      .Bind(13, std::string_view(record.request_json))
      .Bind(14, record.create_time_ms)
      .Bind(15, std::string_view(record.owner));
  insert.Run();
}

bool SqliteStore::UpdateOperation(const OperationRecord& record) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement update = db_.Prepare(
      "UPDATE operations SET state = ?2, progress = ?3, start_time_ms = ?4, end_time_ms = ?5, "
      "result_status = ?6, error = ?7 WHERE id = ?1");
  update.Bind(1, std::string_view(record.id));
  BindOperationProgress(update, record);
  update.Run();
  return db_.Changes() > 0;
}

std::size_t SqliteStore::UpdateComputation(const std::string& computation_id, const OperationRecord& progress) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement update = db_.Prepare(
      "UPDATE operations SET state = ?2, progress = ?3, start_time_ms = ?4, end_time_ms = ?5, "
      "result_status = ?6, error = ?7 WHERE computation_id = ?1 AND state IN (?8, ?9)");
  update.Bind(1, std::string_view(computation_id));
  BindOperationProgress(update, progress);
  update.Bind(8, OperationStateToString(OperationState::kQueued))
      .Bind(9, OperationStateToString(OperationState::kRunning));
  update.Run();
  return static_cast<std::size_t>(db_.Changes());
}

bool SqliteStore::EraseOperation(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement erase = db_.Prepare("DELETE FROM operations WHERE id = ?1");
  erase.Bind(1, std::string_view(id));
  erase.Run();
  return db_.Changes() > 0;
}

std::optional<OperationRecord> SqliteStore::GetOperation(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement query = db_.Prepare("SELECT " + kOperationColumns + " FROM operations WHERE id = ?1");
  query.Bind(1, std::string_view(id));
  if (!query.Step()) return std::nullopt;
  return OperationFromRow(db_.path(), query);
}

std::vector<OperationRecord> SqliteStore::ListOperations(std::uint64_t after_sequence,
                                                         std::size_t limit) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement query = db_.Prepare("SELECT " + kOperationColumns +
                                " FROM operations WHERE sequence > ?1 ORDER BY sequence LIMIT ?2");
  query.Bind(1, ClampToInt64(after_sequence)).Bind(2, ClampToInt64(limit));
  return OperationsFromRows(db_.path(), query);
}

std::vector<OperationRecord> SqliteStore::Unfinished() {
  std::lock_guard<std::mutex> lock(mu_);
  Statement query = db_.Prepare("SELECT " + kOperationColumns +
                                " FROM operations WHERE state IN (?1, ?2) ORDER BY sequence");
  query.Bind(1, OperationStateToString(OperationState::kQueued))
      .Bind(2, OperationStateToString(OperationState::kRunning));
  return OperationsFromRows(db_.path(), query);
}

std::size_t SqliteStore::EraseOperationsDoneBefore(std::int64_t time_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement erase = db_.Prepare(
      "DELETE FROM operations WHERE end_time_ms IS NOT NULL AND end_time_ms < ?1 AND state NOT IN "
      "(?2, ?3)");
  erase.Bind(1, time_ms)
      .Bind(2, OperationStateToString(OperationState::kQueued))
      .Bind(3, OperationStateToString(OperationState::kRunning));
  erase.Run();
  return static_cast<std::size_t>(db_.Changes());
}

std::uint64_t SqliteStore::MaxSequence() {
  std::lock_guard<std::mutex> lock(mu_);
  return QueryUint64Locked("SELECT COALESCE(MAX(sequence), 0) FROM operations");
}

// --- eviction ---

void SqliteStore::EvictLocked(ByteCounts& counts, const std::string& spared_key) {
  if (options_.max_bytes == 0) return;
  while (counts.total() > options_.max_bytes) {
    std::string key;
    std::uint64_t bytes = 0;
    {
      Statement oldest = db_.Prepare(
          "SELECT key, bytes FROM intermediates WHERE key != ?1 ORDER BY last_used_ms, key LIMIT "
          "1");
      oldest.Bind(1, std::string_view(spared_key));
      if (oldest.Step()) {
        key = oldest.ColumnText(0);
        bytes = static_cast<std::uint64_t>(oldest.ColumnInt64(1));
      }
    }
    if (!key.empty()) {
      db_.Prepare("DELETE FROM intermediates WHERE key = ?1").Bind(1, std::string_view(key)).Run();
      counts.intermediates -= bytes;
      continue;
    }
    {
      Statement oldest = db_.Prepare(
          "SELECT hash, bytes FROM results WHERE held = 0 AND hash != ?1 ORDER BY last_read_ms, "
          "hash LIMIT 1");
      oldest.Bind(1, std::string_view(spared_key));
      if (!oldest.Step()) return;  // only held results and the spared entry are left
      key = oldest.ColumnText(0);
      bytes = static_cast<std::uint64_t>(oldest.ColumnInt64(1));
    }
    db_.Prepare("DELETE FROM results WHERE hash = ?1").Bind(1, std::string_view(key)).Run();
    counts.results -= bytes;
  }
}

// --- results ---

bool SqliteStore::PutResult(const ResultRecord& record) {
  std::lock_guard<std::mutex> lock(mu_);
  {
    Statement exists = db_.Prepare("SELECT 1 FROM results WHERE hash = ?1");
    if (exists.Bind(1, std::string_view(record.hash)).Step()) return false;
  }
  const std::uint64_t bytes = record.bytes();
  if (options_.max_bytes != 0 && counts_.held_results + bytes > options_.max_bytes) {
    throw StoreError(StoreError::Kind::kFull, 0,
                     db_.path() + ": storing result " + record.hash + " (" + std::to_string(bytes) +
                         " bytes): the results no client has read yet (" +
                         std::to_string(counts_.held_results) +
                         " bytes) and it would pass the store's bound of " +
                         std::to_string(options_.max_bytes) + " bytes");
  }
  ByteCounts counts = counts_;
  Transaction transaction(db_);
  db_.Prepare(
         "INSERT INTO results (hash, body, status, message, bytes, created_ms, last_read_ms, held) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)")
      .Bind(1, std::string_view(record.hash))
      .BindBlob(2, record.body)
      .Bind(3, StatusToString(record.status))
      .Bind(4, std::string_view(record.message))
      .Bind(5, static_cast<std::int64_t>(bytes))
      .Bind(6, record.created_ms)
      .Bind(7, record.last_read_ms)
      .Bind(8, static_cast<std::int64_t>(record.held ? 1 : 0))
      .Run();
  counts.results += bytes;
  if (record.held) counts.held_results += bytes;
  EvictLocked(counts, record.hash);
  transaction.Commit();
  counts_ = counts;
  return true;
}

std::optional<ResultRecord> SqliteStore::GetResult(const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement query = db_.Prepare(
      "SELECT hash, body, status, message, created_ms, last_read_ms, held FROM results WHERE hash "
      "= ?1");
  query.Bind(1, std::string_view(hash));
  if (!query.Step()) return std::nullopt;
  ResultRecord record;
  record.hash = query.ColumnText(0);
  record.body = query.ColumnBlob(1);
  record.status = StatusFromText(db_.path(), query.ColumnText(2));
  record.message = query.ColumnText(3);
  record.created_ms = query.ColumnInt64(4);
  record.last_read_ms = query.ColumnInt64(5);
  record.held = query.ColumnInt64(6) != 0;
  return record;
}

bool SqliteStore::MarkRead(const std::string& hash, std::int64_t now_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  std::uint64_t released = 0;  // the bytes that stop being held
  {
    Statement query = db_.Prepare("SELECT bytes, held FROM results WHERE hash = ?1");
    if (!query.Bind(1, std::string_view(hash)).Step()) return false;
    if (query.ColumnInt64(1) != 0) released = static_cast<std::uint64_t>(query.ColumnInt64(0));
  }
  db_.Prepare("UPDATE results SET held = 0, last_read_ms = ?2 WHERE hash = ?1")
      .Bind(1, std::string_view(hash))
      .Bind(2, now_ms)
      .Run();
  counts_.held_results -= released;
  return true;
}

std::uint64_t SqliteStore::ResultBytes() {
  std::lock_guard<std::mutex> lock(mu_);
  return counts_.results;
}

std::uint64_t SqliteStore::HeldResultBytes() {
  std::lock_guard<std::mutex> lock(mu_);
  return counts_.held_results;
}

// --- intermediates ---

bool SqliteStore::PutIntermediate(const std::string& key, const std::string& blob,
                                  std::int64_t now_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  const std::uint64_t bytes = blob.size();
  if (options_.max_bytes != 0 && counts_.held_results + bytes > options_.max_bytes) return false;
  ByteCounts counts = counts_;
  Transaction transaction(db_);
  {
    Statement previous = db_.Prepare("SELECT bytes FROM intermediates WHERE key = ?1");
    if (previous.Bind(1, std::string_view(key)).Step()) {
      counts.intermediates -= static_cast<std::uint64_t>(previous.ColumnInt64(0));
    }
  }
  db_.Prepare(
         "INSERT OR REPLACE INTO intermediates (key, blob, bytes, last_used_ms) VALUES (?1, ?2, "
         "?3, ?4)")
      .Bind(1, std::string_view(key))
      .BindBlob(2, blob)
      .Bind(3, static_cast<std::int64_t>(bytes))
      .Bind(4, now_ms)
      .Run();
  counts.intermediates += bytes;
  EvictLocked(counts, key);
  transaction.Commit();
  counts_ = counts;
  return true;
}

std::optional<std::string> SqliteStore::GetIntermediate(const std::string& key,
                                                        std::int64_t now_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  std::string blob;
  {
    Statement query = db_.Prepare("SELECT blob FROM intermediates WHERE key = ?1");
    if (!query.Bind(1, std::string_view(key)).Step()) return std::nullopt;
    blob = query.ColumnBlob(0);
  }
  db_.Prepare("UPDATE intermediates SET last_used_ms = ?2 WHERE key = ?1")
      .Bind(1, std::string_view(key))
      .Bind(2, now_ms)
      .Run();
  return blob;
}

bool SqliteStore::EraseIntermediate(const std::string& key) {
  std::lock_guard<std::mutex> lock(mu_);
  std::uint64_t bytes = 0;
  {
    Statement query = db_.Prepare("SELECT bytes FROM intermediates WHERE key = ?1");
    if (!query.Bind(1, std::string_view(key)).Step()) return false;
    bytes = static_cast<std::uint64_t>(query.ColumnInt64(0));
  }
  db_.Prepare("DELETE FROM intermediates WHERE key = ?1").Bind(1, std::string_view(key)).Run();
  counts_.intermediates -= bytes;
  return true;
}

std::uint64_t SqliteStore::IntermediateBytes() {
  std::lock_guard<std::mutex> lock(mu_);
  return counts_.intermediates;
}

}  // namespace pkbarrier::server::store
