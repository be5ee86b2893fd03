// The operations' write-through to the durable store, and their recovery after a restart
// (issue 13): every accepted operation is a row of the store's operations table
// (sqlite_store.h), with its owner, from the moment it is accepted; its state is written at each of its
// transitions (running, done; not its progress); a restart — graceful or kill -9 —
// rebuilds every stored operation: done ones as they ended, queued and running ones
// queued again on one fresh computation per stored computation (at-least-once: results
// are content-addressed, so running one again is harmless).
//
// A graceful shutdown writes nothing for the operations it stops: they stay queued or
// running in the store and run again after the restart.
//
// Thread-safe (the store serialises its writes); borrows the store, which must outlive it.
#ifndef PKBARRIER_SERVER_STORE_OPERATION_JOURNAL_H_
#define PKBARRIER_SERVER_STORE_OPERATION_JOURNAL_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "operation.h"
#include "store/sqlite_store.h"

namespace pkbarrier::server::store {

// Wall-clock times as the stores keep them: milliseconds since the Unix epoch (UTC).
std::int64_t ToEpochMs(WallClock::time_point t);
WallClock::time_point FromEpochMs(std::int64_t ms);

// An OperationError as JSON text ({"reason", "deadline_s", "request_id", "over_budget"})
// and back; a text this build cannot read is an internal error (it is still an error).
std::string OperationErrorToJson(const OperationError& error);
OperationError OperationErrorFromJson(const std::string& text);

// An operation's (or computation's) snapshot as JSON text, for the distributed store
// (redis_cluster.h): {"state": "queued"|…, "progress", "create_ms", "start_ms"?, "end_ms"?,
// "result_status"?, "error"?} (times in ms since the Unix epoch), and back; the version is
// not carried (each process counts its own changes). A text this build cannot read is
// a failed snapshot with an internal error.
std::string OperationSnapshotToJson(const OperationSnapshot& snapshot);
OperationSnapshot OperationSnapshotFromJson(const std::string& text);

class OperationJournal {
 public:
  explicit OperationJournal(SqliteStore& store) : store_(store) {}

  // A new operation (on a new computation, or joined to one in flight), queued. Throws
  // StoreError: the caller refuses the submission (503 store-unavailable).
  void Accepted(const Operation& op);
  // Undoes Accepted for a submission refused after it (the queue was full). Never throws.
  void Forget(const Operation& op) noexcept;
  // The computation's state now, written to each of its operations that is not done on
  // its own (those their clients cancelled keep their own end). Throws StoreError.
  void ComputationChanged(const Computation& computation);
  // This operation's own end (its client cancelled it). Throws StoreError.
  void OperationChanged(const Operation& op);
  // Deletes the operations done before `before`; returns how many.
  std::size_t ExpireDoneBefore(WallClock::time_point before);

  struct Recovery {
    // Every stored operation whose request this build still accepts, in sequence order.
    std::vector<std::shared_ptr<Operation>> operations;
    // The computations of the queued and running ones, fresh and queued (in the order of
    // their first operation), to be handed to the workers.
    std::vector<std::shared_ptr<Computation>> to_queue;
    // Stored operations whose request this build refuses (a newer schema, a rule that
    // changed): not restored; the caller logs them.
    std::vector<std::string> dropped;
    std::uint64_t max_sequence = 0;  // where the service continues numbering
  };
  // Reads every stored operation back (at startup, before any submission). Throws
  // StoreError.
  Recovery Recover();

 private:
  SqliteStore& store_;
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_OPERATION_JOURNAL_H_
