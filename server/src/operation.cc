#include "operation.h"

#include <algorithm>

namespace pkbarrier::server {

const char* OperationStateToString(OperationState state) {
  switch (state) {
    case OperationState::kQueued: return "queued";
    case OperationState::kRunning: return "running";
    case OperationState::kSucceeded: return "succeeded";
    case OperationState::kFailed: return "failed";
    case OperationState::kCancelled: return "cancelled";
  }
  return "unknown";
}

OperationState OperationError::state() const {
  return reason == Reason::kDeadline || reason == Reason::kInternal || reason == Reason::kOverBudget
             ? OperationState::kFailed
             : OperationState::kCancelled;
}

OperationSnapshot EndedByClient(OperationSnapshot s) {
  s.state = OperationState::kCancelled;
  s.end_time = WallClock::now();
  s.error = OperationError{s.started ? OperationError::Reason::kCancelledByClient
                                     : OperationError::Reason::kCancelledBeforeStart,
                           0.0, {}};
  return s;
}

Computation::Computation(std::string id, std::shared_ptr<const api::ResolvedAnalysis> analysis, std::string request_id)
    : id_(std::move(id)), analysis_(std::move(analysis)), request_id_(std::move(request_id)) {
  s_.create_time = WallClock::now();
}

Computation::Computation(std::string id, std::shared_ptr<const api::ResolvedAnalysis> analysis, std::string request_id,
                         const OperationSnapshot& restored)
    : Computation(std::move(id), std::move(analysis), std::move(request_id)) {
  s_ = restored;
  if (s_.done()) {
    // Its end on the steady clock: as long ago as its wall-clock end (the time to live).
    const auto ago = std::max(WallClock::duration::zero(), WallClock::now() - s_.end_time);
    done_at_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(ago);
  }
}

std::shared_ptr<Computation> Computation::Mirror(std::string id, std::shared_ptr<const api::ResolvedAnalysis> analysis,
                                                std::string request_id, const OperationSnapshot& state,
                                                std::uint64_t rev) {
  auto c = std::make_shared<Computation>(std::move(id), std::move(analysis), std::move(request_id), state);
  c->mirror_ = true;
  c->remote_rev_ = rev;
  return c;
}

bool Computation::ApplyRemote(std::uint64_t rev, const OperationSnapshot& state) {
  std::lock_guard<std::mutex> lock(mu_);
  if (rev <= remote_rev_ || s_.done()) return false;
  remote_rev_ = rev;
  const std::uint64_t version = s_.version;
  s_ = state;
  s_.version = version;
  if (s_.done()) {
    const auto ago = std::max(WallClock::duration::zero(), WallClock::now() - s_.end_time);
    done_at_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(ago);
  }
  ChangedLocked();
  return true;
}

OperationSnapshot Computation::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return s_;
}

void Computation::ChangedLocked() {
  ++s_.version;
  if (s_.done() && !done_at_) done_at_ = Clock::now();
  cv_.notify_all();
}

bool Computation::MarkRunning(Clock::time_point deadline) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return false;
  s_.state = OperationState::kRunning;
  s_.started = true;
  s_.start_time = WallClock::now();
  deadline_ = deadline;
  ChangedLocked();
  return true;
}

void Computation::SetProgress(double fraction) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return;
  const double f = std::clamp(fraction, 0.0, 1.0);
  // Publish only visible steps (1 %) so that event streams are not flooded.
  if (f < s_.progress + 0.01 && f < 1.0) return;
  if (f <= s_.progress) return;
  s_.progress = f;
  ChangedLocked();
}

void Computation::Succeed(Status result_status) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return;
  s_.state = OperationState::kSucceeded;
  s_.progress = 1.0;
  s_.end_time = WallClock::now();
  s_.result_status = result_status;
  ChangedLocked();
}

void Computation::Fail(OperationError error) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return;
  s_.state = error.state();
  s_.end_time = WallClock::now();
  s_.error = std::move(error);
  ChangedLocked();
}

void Computation::RequestCancelLocked(CancelReason reason) {
  if (s_.done()) return;
  if (cancel_reason_ == CancelReason::kNone) cancel_reason_ = reason;
  cancel_.RequestCancel();
  if (s_.state == OperationState::kQueued) {
    s_.state = OperationState::kCancelled;
    s_.end_time = WallClock::now();
    s_.error = OperationError{reason == CancelReason::kShutdown ? OperationError::Reason::kShutdown
                                                                 : OperationError::Reason::kCancelledBeforeStart,
                              0.0, {}};
  }
  ChangedLocked();
}

void Computation::RequestCancel(CancelReason reason) {
  std::lock_guard<std::mutex> lock(mu_);
  RequestCancelLocked(reason);
}

Computation::CancelReason Computation::cancel_reason() const {
  std::lock_guard<std::mutex> lock(mu_);
  return cancel_reason_;
}

std::optional<Clock::time_point> Computation::deadline() const {
  std::lock_guard<std::mutex> lock(mu_);
  return deadline_;
}

std::optional<Clock::time_point> Computation::done_at() const {
  std::lock_guard<std::mutex> lock(mu_);
  return done_at_;
}

bool Computation::TryAttach() {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done() || cancel_reason_ != CancelReason::kNone) return false;
  ++wanted_;
  return true;
}

int Computation::wanted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return wanted_;
}

Operation::Operation(std::string id, std::uint64_t sequence, std::shared_ptr<Computation> computation,
                     std::string request_id, std::string owner)
    : id_(std::move(id)),
      sequence_(sequence),
      computation_(std::move(computation)),
      request_id_(std::move(request_id)),
      owner_(std::move(owner)),
      create_time_(WallClock::now()) {}

Operation::Operation(std::string id, std::uint64_t sequence, std::shared_ptr<Computation> computation,
                     std::string request_id, WallClock::time_point create_time, std::string owner)
    : id_(std::move(id)),
      sequence_(sequence),
      computation_(std::move(computation)),
      request_id_(std::move(request_id)),
      owner_(std::move(owner)),
      create_time_(create_time) {}

OperationSnapshot Operation::SnapshotLocked() const {
  if (own_end_) return *own_end_;
  OperationSnapshot s = computation_->s_;
  s.create_time = create_time_;
  return s;
}

OperationSnapshot Operation::Snapshot() const {
  std::lock_guard<std::mutex> lock(computation_->mu_);
  return SnapshotLocked();
}

Operation::CancelOutcome Operation::Cancel() {
  Computation& c = *computation_;
  std::lock_guard<std::mutex> lock(c.mu_);
  CancelOutcome out;
  out.snapshot = SnapshotLocked();
  if (out.snapshot.done()) return out;
  OperationSnapshot end = EndedByClient(out.snapshot);
  ++end.version;
  own_end_ = end;
  own_done_at_ = Clock::now();
  out.cancelled = true;
  out.snapshot = end;
  if (c.mirror_) {
    c.cv_.notify_all();
  } else if (--c.wanted_ == 0) {
    c.RequestCancelLocked(Computation::CancelReason::kClient);
    out.computation_stopped = true;
  } else {
    c.cv_.notify_all();  // this operation's waiters
  }
  return out;
}

void Operation::ApplyOwnEnd(const OperationSnapshot& end) {
  std::lock_guard<std::mutex> lock(computation_->mu_);
  if (SnapshotLocked().done()) return;
  own_end_ = end;
  own_end_->version = computation_->s_.version + 1;
  own_done_at_ = Clock::now();
  computation_->cv_.notify_all();
}

std::optional<Clock::time_point> Operation::done_at() const {
  std::lock_guard<std::mutex> lock(computation_->mu_);
  return own_done_at_ ? own_done_at_ : computation_->done_at_;
}

OperationSnapshot Operation::WaitForChange(std::uint64_t seen_version, Clock::time_point until) const {
  std::unique_lock<std::mutex> lock(computation_->mu_);
  computation_->cv_.wait_until(lock, until, [&] {
    const OperationSnapshot s = SnapshotLocked();
    return s.version != seen_version || s.done();
  });
  return SnapshotLocked();
}

OperationSnapshot Operation::WaitUntilDone(Clock::time_point until) const {
  std::unique_lock<std::mutex> lock(computation_->mu_);
  computation_->cv_.wait_until(lock, until, [&] { return own_end_ || computation_->s_.done(); });
  return SnapshotLocked();
}

}  // namespace pkbarrier::server
