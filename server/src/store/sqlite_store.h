// The embedded durable store (issue 13): operations, results and intermediates in one
// SQLite database file, so that a restart — graceful or kill -9 — keeps every accepted
// operation and every computed result. This is the storage layer only: the service's
// OperationStore, ResultCache and JobQueue are not yet built on it.
//
// Tables (schema version 2, in PRAGMA user_version; version 2 added operations.owner):
//   operations     one row per accepted operation: its identity, its canonical request
//                  (so that a restart can validate and queue it again), its state and
//                  its owner (the submitting token's owner id, access_tokens.h)
//   results        result documents by content hash, with their typed status
//   intermediates  opaque blobs by key (a result's hash): the core objects later analyses
//                  reuse (DurableResultCache writes them; their codec,
//                  api/intermediate_codec.h, is not part of this layer)
//
// Durability: every method that writes commits before it returns (WAL mode, synchronous=
// NORMAL): a row a write returned for survives a crash of the process; a crash in the middle
// of a write leaves the database as it was before that write.
//
// Size bound and eviction rule (Options::max_bytes, 0 = unbounded). The store counts the
// bytes of result bodies and intermediate blobs (their `bytes` columns; not the file's size,
// which SQLite's pages and indexes make larger). When a write takes that count past
// max_bytes, the store deletes, in this order, until the count is back within the bound:
//   1. intermediates, least recently used first (last_used_ms: written or read);
//   2. results that a client has read (held = 0), least recently read first (last_read_ms);
// and never a result no client has read yet (held = 1): the operation that computed it has
// not been answered. So PutResult throws StoreError of kind full — and evicts nothing — when
// the held results and the new one alone would pass the bound (the service answers 503 with
// Retry-After); PutIntermediate stores nothing and returns false when the blob does not fit
// beside the held results. The entry being written is never evicted by its own write. Ties
// in recency are broken by key, so the order is deterministic.
//
// Thread-safe: every member function may be called from any thread; one mutex serialises
// them over the one connection (SQLite's single writer). The store owns its connection.
#ifndef PKBARRIER_SERVER_STORE_SQLITE_STORE_H_
#define PKBARRIER_SERVER_STORE_SQLITE_STORE_H_

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "operation.h"
#include "pkbarrier/status.h"
#include "store/sqlite_database.h"

namespace pkbarrier::server::store {

// One operation as stored. Times are milliseconds since the Unix epoch (UTC).
struct OperationRecord {
  std::string id;              // the operation's id (primary key)
  std::uint64_t sequence = 0;  // its creation order, unique: ListOperations pages by it
  std::string computation_id;  // the computation it is attached to (single flight)
  std::string result_hash;     // the content hash of its result (the results key)
  std::string kind;            // the analysis kind ("endpoints", "partition", ...)
  std::string request_id;      // the request that submitted it (for the logs)
  std::string owner;           // the owner id of the token that submitted it; "" without one
  std::string request_json;    // the canonical request, as JSON text
  OperationState state = OperationState::kQueued;
  double progress = 0.0;  // fraction done, in [0, 1]
  std::int64_t create_time_ms = 0;
  std::optional<std::int64_t> start_time_ms;  // once it started running
  std::optional<std::int64_t> end_time_ms;    // once it is done
  std::optional<Status> result_status;        // when succeeded: its result's status
  std::optional<std::string> error_json;      // when failed / cancelled: the problem, as JSON text
};

// One result as stored.
struct ResultRecord {
  std::string hash;               // content hash of the canonical request + schema + code version
  std::string body;               // the compact result JSON, byte for byte as served
  Status status = Status::kOk;    // its outcome, typed (the body's "status" was written from it)
  std::string message;            // and its message
  std::int64_t created_ms = 0;    // when it was stored, ms since the Unix epoch
  std::int64_t last_read_ms = 0;  // its last read (MarkRead), ms since the Unix epoch; 0 if never
  bool held = true;               // no client has read it yet: eviction never deletes it
  // The bytes it counts against the size bound: the body's size.
  std::uint64_t bytes() const { return body.size(); }
};

// The key of intermediate `slot` (e.g. "endpoints") of the result `result_hash`.
std::string IntermediateKey(const std::string& result_hash, const std::string& slot);

class SqliteStore {
 public:
  struct Options {
    // The bound on the bytes of result bodies + intermediate blobs, in bytes; 0 = unbounded.
    // The header's eviction rule keeps the store within it.
    std::uint64_t max_bytes = 0;
    // How long a write waits for a lock another connection holds, in milliseconds, before
    // it fails (kind other, SQLITE_BUSY). One process owns the file, so this matters only
    // for a tool reading it meanwhile.
    int busy_timeout_ms = 5000;
    // A hard cap on the file, in pages of 4096 bytes (PRAGMA max_page_count); 0 keeps
    // SQLite's own (about 4 TiB). A write past it fails as on a full disk (kind full); it is
    // how the tests fill the disk.
    std::int64_t max_page_count = 0;
  };

  // Opens or creates the database file `path` (its directory must exist and be writable),
  // migrating its schema to this build's version. Throws StoreError: cannot_open, corrupt
  // (sqlite_database.h), other for a schema newer than this build.
  explicit SqliteStore(std::string path, Options options);
  explicit SqliteStore(std::string path) : SqliteStore(std::move(path), Options()) {}

  const std::string& path() const { return db_.path(); }

  // --- operations ---
  // Inserts a new operation. Throws StoreError (kind other) when its id or sequence is taken.
  void PutOperation(const OperationRecord& record);
  // Writes the mutable part of the operation `record.id` (state, progress, start and end
  // times, result_status, error_json); false when there is no such operation.
  bool UpdateOperation(const OperationRecord& record);
  // Writes the mutable part of `progress` (as UpdateOperation) to every operation of the
  // computation `computation_id` that is not done (queued or running): the operations that
  // share one computation follow it, except those their clients cancelled. Returns how many.
  std::size_t UpdateComputation(const std::string& computation_id, const OperationRecord& progress);
  // Deletes the operation `id` (a submission refused after it was written); false when
  // there is none.
  bool EraseOperation(const std::string& id);
  std::optional<OperationRecord> GetOperation(const std::string& id);
  // Operations with sequence > after_sequence in sequence order, at most `limit`.
  std::vector<OperationRecord> ListOperations(std::uint64_t after_sequence, std::size_t limit);
  // The operations queued or running, in sequence order: what a restart queues again.
  std::vector<OperationRecord> Unfinished();
  // Deletes the operations done (succeeded, failed, cancelled) with end_time_ms < time_ms;
  // returns how many.
  std::size_t EraseOperationsDoneBefore(std::int64_t time_ms);
  // The largest sequence stored, 0 when there are none: where a restart continues numbering.
  std::uint64_t MaxSequence();

  // --- results ---
  // Stores `record` (its held, created_ms and last_read_ms as given; a new result is held)
  // and evicts what the size bound requires. False, with nothing changed, when a result
  // with that hash is stored already (it is the same result: the hash addresses content).
  // Throws StoreError kind full when the bound cannot be kept (the header's rule) or the
  // disk is full.
  bool PutResult(const ResultRecord& record);
  // The result `hash`, or nullopt. Does not count as a read (MarkRead does).
  std::optional<ResultRecord> GetResult(const std::string& hash);
  // A client read the result `hash` at now_ms: it is no longer held, and its recency is
  // now_ms. False when there is no such result.
  bool MarkRead(const std::string& hash, std::int64_t now_ms);
  std::uint64_t ResultBytes();  // the bytes of every stored result body
  std::uint64_t HeldResultBytes();  // the bytes of the held ones (never evicted)
  std::uint64_t max_bytes() const { return options_.max_bytes; }

  // --- intermediates ---
  // Stores (or replaces) the blob under `key`, used at now_ms, and evicts what the size
  // bound requires. False, with nothing stored, when it does not fit beside the held
  // results. Throws StoreError kind full when the disk is full.
  bool PutIntermediate(const std::string& key, const std::string& blob, std::int64_t now_ms);
  // The blob under `key`, or nullopt; a hit makes now_ms its recency.
  std::optional<std::string> GetIntermediate(const std::string& key, std::int64_t now_ms);
  // False when there is no such key.
  bool EraseIntermediate(const std::string& key);
  std::uint64_t IntermediateBytes();  // the bytes of every stored intermediate blob

 private:
  // The byte counts of the size bound, kept beside the tables (summed from them on open)
  // and changed only once a write has committed.
  struct ByteCounts {
    std::uint64_t results = 0;        // every result body
    std::uint64_t held_results = 0;   // the bodies of held results (never evicted)
    std::uint64_t intermediates = 0;  // every intermediate blob
    std::uint64_t total() const { return results + intermediates; }
  };
  // Deletes per the eviction rule, in the caller's transaction, until `counts` is within
  // max_bytes, sparing the entry being written (the result hash or intermediate key
  // `spared_key`). The callers first check that the held results and that entry fit, so
  // it always gets there.
  void EvictLocked(ByteCounts& counts, const std::string& spared_key);
  // The first column of the first row of `sql` (a constant query), 0 without a row.
  std::uint64_t QueryUint64Locked(const std::string& sql);

  const Options options_;
  std::mutex mu_;
  SqliteDatabase db_;  // guarded by mu_
  ByteCounts counts_;  // guarded by mu_
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_SQLITE_STORE_H_
