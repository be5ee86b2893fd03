#include "pkbarrier/levelset/level_set_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "pkbarrier/levelset/time_integration.h"

#include "lax_friedrichs_rhs.h"

namespace pkbarrier::levelset {

namespace {

// The convergence test in τ (level_set_solver.h): at the end of every convergence_window
// of game time V is compared with its copy from the start of the window, by the criterion.
// Holds that copy (one grid of values, none with kNone).
class ConvergenceWindow {
 public:
  ConvergenceWindow(const LevelSetOptions& options, const std::vector<double>& values)
      : options_(options), enabled_(options.convergence != ConvergenceCriterion::kNone) {
    if (enabled_) snapshot_ = values;
  }

  // After a step to τ = t with values v: whether a window ended at t with V unchanged. A
  // window that ends starts the next one at t. `rhs` lends its slabs for the kValueChange
  // reduction.
  bool EndsConverged(double t, const double* v, detail::LaxFriedrichsRhs* rhs) {
    if (!enabled_ || !(t - start_ >= options_.convergence_window * (1.0 - 1e-12))) return false;
    bool converged = false;
    if (options_.convergence == ConvergenceCriterion::kValueChange) {
      converged = rhs->MaxAbsDifference(v, snapshot_.data()) <= options_.convergence_tolerance * (t - start_);
    } else {
      converged = true;
      for (std::size_t i = 0; i < snapshot_.size() && converged; ++i) {
        converged = (v[i] <= 0.0) == (snapshot_[i] <= 0.0);
      }
    }
    std::copy(v, v + snapshot_.size(), snapshot_.begin());
    start_ = t;
    return converged;
  }

 private:
  const LevelSetOptions& options_;
  const bool enabled_;
  std::vector<double> snapshot_;
  double start_ = 0.0;  // τ at the start of the current window
};

}  // namespace

std::size_t CountNonPositive(const std::vector<double>& values) {
  return static_cast<std::size_t>(std::count_if(values.begin(), values.end(), [](double v) { return v <= 0.0; }));
}

LevelSetSummary SolveReachableTube(const Grid& grid, const Hamiltonian& hamiltonian, const LevelSetOptions& options,
                                   const RunContext& context, std::vector<double>* values) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("LevelSetOptions: " + error);
  if (hamiltonian.dims() != grid.dims()) {
    throw std::invalid_argument("SolveReachableTube: hamiltonian.dims() = " + std::to_string(hamiltonian.dims()) +
                                " != grid.dims() = " + std::to_string(grid.dims()));
  }
  if (values == nullptr || values->size() != grid.size()) {
    throw std::invalid_argument("SolveReachableTube: values must have grid.size() = " + std::to_string(grid.size()) +
                                " entries");
  }
  for (int d = 0; d < grid.dims(); ++d) {
    if (grid.nodes(d) < GhostCells(options.spatial) + 1) {
      throw std::invalid_argument("SolveReachableTube: dimension " + std::to_string(d) + " has " +
                                  std::to_string(grid.nodes(d)) + " nodes; " +
                                  SpatialSchemeToString(options.spatial) + " needs >= " +
                                  std::to_string(GhostCells(options.spatial) + 1));
    }
  }
  int threads = options.threads;
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  detail::LaxFriedrichsRhs solver(grid, hamiltonian, options, threads);
  TvdRungeKutta rk(options.time, grid.size());
  ConvergenceWindow window(options, *values);

  LevelSetSummary summary;
  double t = 0.0;
  const double horizon = options.horizon;
  bool last = false;
  const TvdRungeKutta::Rhs rhs = [&solver](const double* v, double* out) { return solver.Rhs(v, out); };
  const TvdRungeKutta::StepSize step_size = [&](double rate) {
    if (!std::isfinite(rate)) return std::numeric_limits<double>::quiet_NaN();
    const double left = horizon - t;
    double dt = rate > 0.0 ? options.cfl / rate : left;
    if (options.max_step > 0.0) dt = std::min(dt, options.max_step);
    last = dt >= left;
    return last ? left : dt;
  };
  double* v = values->data();
  // Ends the solve at the current τ, before the horizon.
  auto stop = [&](Status status, Termination termination, const std::string& message) {
    summary.status = status;
    summary.termination = termination;
    summary.message = message;
    summary.t_reached = t;
    return summary;
  };

  while (t < horizon) {
    if (context.Cancelled()) {
      return stop(Status::kCancelled, Termination::kCancelled,
                  "cancelled at tau = " + std::to_string(t) + " after " + std::to_string(summary.steps) + " steps");
    }
    if (summary.steps >= options.max_steps) {
      return stop(Status::kSolverFailure, Termination::kCflFailure,
                  "max_steps = " + std::to_string(options.max_steps) + " reached at tau = " + std::to_string(t) +
                      " (the time step collapsed)");
    }
    const double dt = rk.Step(rhs, step_size, v);
    if (!std::isfinite(dt) || dt <= 0.0) {  // a non-finite flux makes the rate NaN (LaxFriedrichsRhs::Rhs)
      return stop(Status::kSolverFailure, Termination::kCflFailure,
                  "non-finite rate or value at step " + std::to_string(summary.steps + 1) + ", tau = " +
                      std::to_string(t));
    }
    t = last ? horizon : t + dt;
    ++summary.steps;
    context.Progress(std::min(1.0, t / horizon));

    if (window.EndsConverged(t, v, &solver)) {
      summary.converged = true;
      summary.converged_at = t;
      if (t < horizon) {
        return stop(summary.status, Termination::kConverged,
                    std::string("converged (") + ConvergenceCriterionToString(options.convergence) + ") at tau = " +
                        std::to_string(t) + " after " + std::to_string(summary.steps) + " steps");
      }
    }
  }
  summary.t_reached = t;
  summary.message = "reached the horizon tau = " + std::to_string(t) + " in " + std::to_string(summary.steps) +
                    " steps" + (summary.converged ? " (converged)" : "");
  return summary;
}

}  // namespace pkbarrier::levelset
