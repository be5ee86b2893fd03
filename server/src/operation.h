// One long-running analysis (an AIP-151 operation): its resolved request, state, progress,
// times, and either its cached result or why it has none (routes/operation_json.h renders
// it). A result whose status is not "ok" (no_solution, out_of_domain, solver_failure) is a
// result: the numerics answered, the document says why; only bugs, deadlines and
// cancellation are errors.
//
// Thread-safe: every member function may be called from any thread (one mutex per
// operation; waiters are woken on every change).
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
#include "result_cache.h"

namespace pkbarrier::server {

enum class OperationState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* OperationStateToString(OperationState state);

using Clock = std::chrono::steady_clock;
using WallClock = std::chrono::system_clock;

// Why an operation ended without a result: typed here, rendered as its RFC 9457 problem
// document by the HTTP layer (problems::OperationProblem), which alone picks the codes.
struct OperationError {
  enum class Reason {
    kCancelledBeforeStart,  // a client cancelled it while it was queued
    kCancelledByClient,     // a client cancelled it while it ran
    kDeadline,              // it ran past the deadline of deadline_s
    kShutdown,              // the service stopped before it finished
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

// A consistent copy of an operation's mutable part.
struct OperationSnapshot {
  OperationState state = OperationState::kQueued;
  double progress = 0.0;
  WallClock::time_point create_time, start_time, end_time;
  bool started = false;
  std::optional<OperationError> error;            // when failed / cancelled
  // When succeeded: the cached result (its compact JSON and typed status), shared with the
  // cache — not a copy.
  std::shared_ptr<const CachedResult> result;
  std::uint64_t version = 0;                      // bumps on every change
  bool done() const {
    return state == OperationState::kSucceeded || state == OperationState::kFailed ||
           state == OperationState::kCancelled;
  }
};

class Operation {
 public:
  // `analysis` is the validated, resolved request (shared: it is immutable).
  Operation(std::string id, std::uint64_t sequence, std::shared_ptr<const api::ResolvedAnalysis> analysis,
            std::string request_id);

  const std::string& id() const { return id_; }
  std::uint64_t sequence() const { return sequence_; }
  const char* kind() const { return api::AnalysisKindToString(analysis_->kind()); }
  const std::string& result_hash() const { return analysis_->hash(); }
  const api::ResolvedAnalysis& analysis() const { return *analysis_; }
  const std::string& request_id() const { return request_id_; }
  CancellationToken& cancel_token() { return cancel_; }

  OperationSnapshot Snapshot() const;
  // False if the operation was already done (e.g. cancelled while queued).
  bool MarkRunning(Clock::time_point deadline);
  void SetProgress(double fraction);
  void Succeed(std::shared_ptr<const CachedResult> result);
  void Fail(OperationError error);
  // Why the cancel token fired: a client cancel or the deadline.
  enum class CancelReason { kNone, kClient, kDeadline, kShutdown };
  // Requests cancellation; a queued operation is done at once. Returns the new snapshot.
  OperationSnapshot RequestCancel(CancelReason reason);
  CancelReason cancel_reason() const;
  std::optional<Clock::time_point> deadline() const;
  std::optional<Clock::time_point> done_at() const;  // steady time it became done

  // Waits until the version differs from `seen_version` or the operation is done, or
  // until `until`. Returns the snapshot at return.
  OperationSnapshot WaitForChange(std::uint64_t seen_version, Clock::time_point until) const;
  OperationSnapshot WaitUntilDone(Clock::time_point until) const;
  // Wakes every waiter (used at shutdown).
  void Notify() const { cv_.notify_all(); }

 private:
  void ChangedLocked();

  const std::string id_;
  const std::uint64_t sequence_;
  const std::shared_ptr<const api::ResolvedAnalysis> analysis_;
  const std::string request_id_;
  CancellationToken cancel_;

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  OperationSnapshot s_;
  CancelReason cancel_reason_ = CancelReason::kNone;
  std::optional<Clock::time_point> deadline_;
  std::optional<Clock::time_point> done_at_;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_OPERATION_H_
