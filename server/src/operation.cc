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

Operation::Operation(std::string id, std::uint64_t sequence, std::shared_ptr<const api::ResolvedAnalysis> analysis,
                     std::string request_id)
    : id_(std::move(id)), sequence_(sequence), analysis_(std::move(analysis)), request_id_(std::move(request_id)) {
  s_.create_time = WallClock::now();
}

OperationSnapshot Operation::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return s_;
}

void Operation::ChangedLocked() {
  ++s_.version;
  if (s_.done() && !done_at_) done_at_ = Clock::now();
  cv_.notify_all();
}

bool Operation::MarkRunning(Clock::time_point deadline) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return false;
  s_.state = OperationState::kRunning;
  s_.started = true;
  s_.start_time = WallClock::now();
  deadline_ = deadline;
  ChangedLocked();
  return true;
}

void Operation::SetProgress(double fraction) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return;
  const double f = std::clamp(fraction, 0.0, 1.0);
  // Publish only visible steps (1 %) so that event streams are not flooded.
  if (f < s_.progress + 0.01 && f < 1.0) return;
  if (f <= s_.progress) return;
  s_.progress = f;
  ChangedLocked();
}

void Operation::Succeed(std::shared_ptr<const CachedResult> result) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return;
  s_.state = OperationState::kSucceeded;
  s_.progress = 1.0;
  s_.end_time = WallClock::now();
  s_.result = std::move(result);
  ChangedLocked();
}

void Operation::Fail(OperationError error) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return;
  s_.state = error.state();
  s_.end_time = WallClock::now();
  s_.error = std::move(error);
  ChangedLocked();
}

OperationSnapshot Operation::RequestCancel(CancelReason reason) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s_.done()) return s_;
  if (cancel_reason_ == CancelReason::kNone) cancel_reason_ = reason;
  cancel_.RequestCancel();
  if (s_.state == OperationState::kQueued) {
    s_.state = OperationState::kCancelled;
    s_.end_time = WallClock::now();
    s_.error = OperationError{OperationError::Reason::kCancelledBeforeStart, 0.0, {}};
    ChangedLocked();
  }
  return s_;
}

Operation::CancelReason Operation::cancel_reason() const {
  std::lock_guard<std::mutex> lock(mu_);
  return cancel_reason_;
}

std::optional<Clock::time_point> Operation::deadline() const {
  std::lock_guard<std::mutex> lock(mu_);
  return deadline_;
}

std::optional<Clock::time_point> Operation::done_at() const {
  std::lock_guard<std::mutex> lock(mu_);
  return done_at_;
}

OperationSnapshot Operation::WaitForChange(std::uint64_t seen_version, Clock::time_point until) const {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_until(lock, until, [&] { return s_.version != seen_version || s_.done(); });
  return s_;
}

OperationSnapshot Operation::WaitUntilDone(Clock::time_point until) const {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_until(lock, until, [&] { return s_.done(); });
  return s_;
}

}  // namespace pkbarrier::server
