// An operation (AIP-151) and the computation behind it.
//
// A Computation is one run of one resolved analysis — queued, running, then succeeded,
// failed or cancelled — shared by every operation that asked for the same result while it
// was in flight (single flight). An Operation is one submission's view of it: its own id,
// creation time, request id and owner, and its own end when its client cancels it. Cancelling an
// operation ends that operation at once; its computation stops (its cancel token fires)
// only when no other operation attached to it still wants it. A deadline or the shutdown
// stops the computation, and every operation attached to it ends with that error.
//
// A succeeded computation keeps its result's typed status, never the result: the result
// lives in the cache alone (result_cache.h), under the operation's result_hash, so that
// an evicted result is freed (routes/operation_json.h says what a reader then sees). The
// cache holds a result for its first reader (ResultCache::PutHeld) until the operation's
// time to live ends, and admission refuses new work (429 results-unfetched) while held
// results fill three quarters of the cache's byte bound (--cache-bytes): an accepted
// operation does not lose its result before a client has read it.
// A result whose status is not "ok" (no_solution, out_of_domain, solver_failure) is a
// result: the numerics answered, the document says why; only bugs, deadlines and
// cancellation are errors.
//
// Thread-safe: every member function may be called from any thread. An operation and its
// computation share one mutex (the computation's); waiters are woken on every change of
// either.
#ifndef PKBARRIER_SERVER_OPERATION_H_
#define PKBARRIER_SERVER_OPERATION_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/resolved_analysis.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"

namespace pkbarrier::server {

enum class OperationState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* OperationStateToString(OperationState state);

using Clock = std::chrono::steady_clock;
using WallClock = std::chrono::system_clock;

// Why an operation ended without a result: typed here, rendered as its RFC 9457 problem
// document by the HTTP layer (problems::OperationProblem), which alone picks the codes.
struct OperationError {
  enum class Reason {
    kCancelledBeforeStart,  // its client cancelled it while its computation was queued
    kCancelledByClient,     // its client cancelled it while its computation ran
    kDeadline,              // the computation ran past the deadline of deadline_s
    kShutdown,              // the service stopped before the computation finished
    kInternal,              // a bug: an exception escaped the computation
    kOverBudget,            // the runtime guard ended it: its real use passed its budget
  };
  OperationError() = default;
  OperationError(Reason r, double deadline, std::string request, std::optional<api::OverBudget> over = std::nullopt)
      : reason(r), deadline_s(deadline), request_id(std::move(request)), over_budget(std::move(over)) {}

  Reason reason = Reason::kInternal;
  double deadline_s = 0.0;   // kDeadline
  std::string request_id;    // kInternal: the request that submitted it (for the log)
  std::optional<api::OverBudget> over_budget;  // kOverBudget: which figure, measured against which budget
  // The state the operation ends in: cancelled for the cancellations and the shutdown,
  // failed otherwise.
  OperationState state() const;
};

// A consistent copy of an operation's (or a computation's) mutable part.
struct OperationSnapshot {
  OperationState state = OperationState::kQueued;
  double progress = 0.0;
  WallClock::time_point create_time, start_time, end_time;
  bool started = false;
  std::optional<OperationError> error;  // when failed / cancelled
  // When succeeded: the status of the result (the result itself is in the cache).
  std::optional<Status> result_status;
  std::uint64_t version = 0;            // bumps on every change
  bool done() const {
    return state == OperationState::kSucceeded || state == OperationState::kFailed ||
           state == OperationState::kCancelled;
  }
};

// `s` ended now by its client's cancel: cancelled, with kCancelledByClient once it had
// started and kCancelledBeforeStart before (the rule of Operation::Cancel, also applied to
// operations in the distributed store).
OperationSnapshot EndedByClient(OperationSnapshot s);

class Computation {
 public:
  // Why the cancel token fired.
  enum class CancelReason { kNone, kClient, kDeadline, kShutdown };

  // `id` names it in the logs (the id of the operation that started it); `analysis` is
  // the validated, resolved request (shared: it is immutable).
  Computation(std::string id, std::shared_ptr<const api::ResolvedAnalysis> analysis, std::string request_id);
  // A done computation as the durable store last wrote it (store/operation_journal.h),
  // after a restart: `restored` (done) is final, nothing runs it again; it became done
  // when its end_time says.
  Computation(std::string id, std::shared_ptr<const api::ResolvedAnalysis> analysis, std::string request_id,
              const OperationSnapshot& restored);

  // A computation that another process runs (the distributed store, store/redis_cluster.h):
  // its state is what the store last published (ApplyRemote), at store revision `rev`;
  // attaching to it and cancelling it are the store's business (the service's), so its own
  // count of wanting operations is not kept and Operation::Cancel never stops it here.
  static std::shared_ptr<Computation> Mirror(std::string id, std::shared_ptr<const api::ResolvedAnalysis> analysis,
                                             std::string request_id, const OperationSnapshot& state, std::uint64_t rev);
  bool mirror() const { return mirror_; }
  // A mirror's new state from the store: taken (and waiters woken) when `rev` is newer than
  // the one it has; returns whether it was.
  bool ApplyRemote(std::uint64_t rev, const OperationSnapshot& state);

  const std::string& id() const { return id_; }
  const char* kind() const { return api::AnalysisKindToString(analysis_->kind()); }
  const std::string& result_hash() const { return analysis_->hash(); }
  const api::ResolvedAnalysis& analysis() const { return *analysis_; }
  const std::string& request_id() const { return request_id_; }
  CancellationToken& cancel_token() { return cancel_; }

  OperationSnapshot Snapshot() const;
  // False if it was already done (cancelled while queued, or failed by the shutdown).
  bool MarkRunning(Clock::time_point deadline);
  void SetProgress(double fraction);
  void Succeed(Status result_status);
  void Fail(OperationError error);
  // Stops it for everyone (the deadline, the shutdown): the token fires; a queued
  // computation is done at once.
  void RequestCancel(CancelReason reason);
  CancelReason cancel_reason() const;
  std::optional<Clock::time_point> deadline() const;
  std::optional<Clock::time_point> done_at() const;  // steady time it became done

  // Attaches one more operation unless it is done or being cancelled (then the caller
  // starts a new computation).
  bool TryAttach();
  // Operations attached and not cancelled.
  int wanted() const;

 private:
  friend class Operation;
  void ChangedLocked();
  void RequestCancelLocked(CancelReason reason);

  const std::string id_;
  const std::shared_ptr<const api::ResolvedAnalysis> analysis_;
  const std::string request_id_;
  CancellationToken cancel_;

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  OperationSnapshot s_;
  CancelReason cancel_reason_ = CancelReason::kNone;
  int wanted_ = 0;
  std::optional<Clock::time_point> deadline_;
  std::optional<Clock::time_point> done_at_;
  bool mirror_ = false;
  std::uint64_t remote_rev_ = 0;  // a mirror's store revision
};

class Operation {
 public:
  // Attaches to `computation` (which must have accepted it: Computation::TryAttach).
  // `owner`: the owner id of the token that submitted it (access_tokens.h), "" without one.
  Operation(std::string id, std::uint64_t sequence, std::shared_ptr<Computation> computation, std::string request_id,
            std::string owner = {});
  // The same, for an operation restored after a restart: its id, sequence, creation
  // time and owner as they were.
  Operation(std::string id, std::uint64_t sequence, std::shared_ptr<Computation> computation, std::string request_id,
            WallClock::time_point create_time, std::string owner = {});

  const std::string& id() const { return id_; }
  std::uint64_t sequence() const { return sequence_; }
  const char* kind() const { return computation_->kind(); }
  const std::string& result_hash() const { return computation_->result_hash(); }
  const std::string& request_id() const { return request_id_; }
  // Who submitted it: a token's owner id; "" when the service had no tokens then. Only
  // that token may cancel it.
  const std::string& owner() const { return owner_; }
  const std::shared_ptr<Computation>& computation() const { return computation_; }

  // The computation's state, with this operation's own creation time, or this
  // operation's own end once its client cancelled it.
  OperationSnapshot Snapshot() const;

  struct CancelOutcome {
    bool cancelled = false;            // false: it was already done (nothing changed)
    bool computation_stopped = false;  // no other operation wanted the computation
    OperationSnapshot snapshot;        // after the cancel
  };
  // Ends this operation now (cancelled, with a 409 problem), unless it is done; stops its
  // computation when no other operation still wants it.
  // On a mirror computation (Computation::Mirror) only this operation ends; the caller
  // tells the store, which decides whether the computation stops.
  CancelOutcome Cancel();
  // This operation's end as another process's cancel wrote it (the distributed store),
  // unless it is done already.
  void ApplyOwnEnd(const OperationSnapshot& end);
  std::optional<Clock::time_point> done_at() const;

  // Waits until the version differs from `seen_version` or the operation is done, or
  // until `until`. Returns the snapshot at return.
  OperationSnapshot WaitForChange(std::uint64_t seen_version, Clock::time_point until) const;
  OperationSnapshot WaitUntilDone(Clock::time_point until) const;

 private:
  OperationSnapshot SnapshotLocked() const;

  const std::string id_;
  const std::uint64_t sequence_;
  const std::shared_ptr<Computation> computation_;
  const std::string request_id_;
  const std::string owner_;
  const WallClock::time_point create_time_;
  // Guarded by computation_->mu_: this operation's end when its client cancelled it.
  std::optional<OperationSnapshot> own_end_;
  std::optional<Clock::time_point> own_done_at_;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_OPERATION_H_
