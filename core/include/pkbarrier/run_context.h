// Cooperative cancellation, a step allowance, progress and diagnostics for long core
// computations. core/ has no logging framework: diagnostics (e.g. CVODE's own messages) go
// to a callback that server/ routes into its log.
#ifndef PKBARRIER_RUN_CONTEXT_H_
#define PKBARRIER_RUN_CONTEXT_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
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

// The CVODE steps one computation may take in all, over every integration it runs (the
// runtime guard of a request's work budget: api/cost.h RunLimits). Each backward
// integrator step takes one (cvode_session.h BackwardRun::Loop). Once a step is refused
// the allowance is spent, and the computation stops as it does when cancelled
// (RunContext::Cancelled); its caller tells the two apart by asking Spent().
// Thread-safe: integrations running on several threads may draw on one allowance.
class StepAllowance {
 public:
  // `max_steps` ≥ 0 steps (infinity or anything past 2^62: no limit).
  explicit StepAllowance(double max_steps)
      : max_steps_(max_steps >= 4.6e18 ? std::numeric_limits<std::int64_t>::max()
                                       : static_cast<std::int64_t>(max_steps > 0.0 ? max_steps : 0.0)) {}
  // One step: true while the allowance lasts, false (and spent from then on) past it.
  bool Take() { return taken_.fetch_add(1, std::memory_order_relaxed) < max_steps_; }
  bool Spent() const { return taken_.load(std::memory_order_relaxed) > max_steps_; }
  // Steps taken so far (the refused one included).
  std::int64_t taken() const { return taken_.load(std::memory_order_relaxed); }
  std::int64_t max_steps() const { return max_steps_; }

 private:
  const std::int64_t max_steps_;
  std::atomic<std::int64_t> taken_{0};
};

// Borrowed by a computation for its duration; the caller owns everything it points to.
// The callbacks are invoked on the computing thread.
struct RunContext {
  const CancellationToken* cancel = nullptr;
  // Shared by every part of the computation (Within and WithoutProgress keep it); null: no
  // limit beyond each integration's own max_steps.
  StepAllowance* steps = nullptr;
  // Fraction of the computation done, in [0, 1], non-decreasing.
  std::function<void(double fraction)> on_progress;
  // Human-readable messages from the numerics (CVODE warnings and errors).
  std::function<void(const std::string& message)> on_diagnostic;

  // Whether to stop now: the token fired or the step allowance is spent.
  bool Cancelled() const {
    return (cancel != nullptr && cancel->IsCancelled()) || (steps != nullptr && steps->Spent());
  }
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
  // This context without its progress: for inner integrations whose caller reports the
  // progress itself (cancellation, the step allowance and diagnostics are kept).
  RunContext WithoutProgress() const {
    RunContext part = *this;
    part.on_progress = nullptr;
    return part;
  }
};

}  // namespace pkbarrier

#endif  // PKBARRIER_RUN_CONTEXT_H_
