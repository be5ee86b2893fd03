// Cooperative cancellation, progress and diagnostics for long core computations.
// core/ has no logging framework: diagnostics (e.g. CVODE's own messages) go to a
// callback that server/ routes into its log.
#ifndef PKBARRIER_RUN_CONTEXT_H_
#define PKBARRIER_RUN_CONTEXT_H_

#include <atomic>
#include <functional>
#include <string>

namespace pkbarrier {

// Thread-safe: any thread may call RequestCancel() while a worker polls IsCancelled().
class CancellationToken {
 public:
  void RequestCancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool IsCancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

// Borrowed by a computation for its duration; the caller owns everything it points to.
// The callbacks are invoked on the computing thread.
struct RunContext {
  const CancellationToken* cancel = nullptr;
  // Fraction of the computation done, in [0, 1], non-decreasing.
  std::function<void(double fraction)> on_progress;
  // Human-readable messages from the numerics (CVODE warnings and errors).
  std::function<void(const std::string& message)> on_diagnostic;

  bool Cancelled() const { return cancel != nullptr && cancel->IsCancelled(); }
  void Progress(double fraction) const {
    if (on_progress) on_progress(fraction);
  }
  void Diagnostic(const std::string& message) const {
    if (on_diagnostic) on_diagnostic(message);
  }
  // The context of one part of this computation: its progress f ∈ [0, 1] is reported as
  // lo + (hi − lo)·f here; cancellation and diagnostics are this context's. Borrows *this,
  // so it must not outlive it.
  RunContext Within(double lo, double hi) const {
    RunContext part = *this;
    part.on_progress = [this, lo, hi](double f) { Progress(lo + (hi - lo) * f); };
    return part;
  }
};

}  // namespace pkbarrier

#endif  // PKBARRIER_RUN_CONTEXT_H_
