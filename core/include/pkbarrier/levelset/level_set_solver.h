// Backward reachable tube of a differential game by the level-set method (issue 4; SPEC §6).
//
// Sign convention. With the game ending at t = 0 and τ = −t ≥ 0 the time to go, the value
// V(x, τ) solves the HJI variational inequality (Mitchell, Bayen & Tomlin 2005)
//   V_t + min(0, H(x, ∇V)) = 0,   i.e.   ∂V/∂τ = min(0, H(x, ∇V)),   V(x, 0) = l(x),
// with H = min_P max_E ∇V·f (hamiltonian.h). {l ≤ 0} is the target; {V(·, τ) ≤ 0} is the
// set of states from which P can force the state into the target within τ whatever E does
// (the capture set). V never increases, so the capture set only grows; at convergence in τ
// it is the infinite-horizon capture region.
//
// Discretisation (method of lines). Space: D⁻, D⁺ per dimension (derivatives.h), the
// Lax–Friedrichs flux of the time-reversed equation V_τ + (−H) = 0 (numerical_hamiltonian.h,
// sign −1, as hj_reachability's time_direction·H):
//   ∂V/∂τ ≈ min(0, −Ĥ_{−H}) = min(0, H(x, (D⁺+D⁻)/2) + Σ_i α_i (D⁺_i − D⁻_i)/2).
// Time: TVD-RK (time_integration.h) with Δτ = cfl / max_x Σ_i α_i(x)/Δx_i from the first stage
// (global dissipation: α_i the grid maxima), the last step shortened to land on the horizon.
//
// Convergence in τ: every `convergence_window` of game time V is compared with its copy
// from the start of the window: kValueChange converges when max_x |ΔV| ≤ tolerance·(elapsed);
// kZeroLevelSet when no node changed the sign of V ≤ 0 (the capture set did not change).
//
// Evaluation of the right-hand side: one pass over the grid per RK stage, a row (the nodes of
// a line along the last, contiguous dimension) at a time: D⁻, D⁺ of every dimension for the
// row's nodes into per-thread row buffers (the last dimension along the row, the others
// across rows from the 2g+1 neighbouring rows: derivatives.h), then at once the flux of the
// row (Hamiltonian::EvaluateLine, vectorised for CvGameHamiltonian). Only global dissipation
// with a gradient-dependent α (the box of all derivatives is needed before any flux) stores
// the derivatives in full-grid arrays and takes a second pass.
//
// Memory: values, 2 RK stages, (with a convergence test) one snapshot, (local dissipation
// with gradient-independent α) dims α arrays, the Hamiltonian's node cache (one entry per
// node, or per last-dimension node when it depends on that coordinate only), (global
// dissipation with gradient-dependent α) 2·dims derivative arrays, and per thread a few
// rows of scratch; all allocated before the first step; nothing is allocated per step.
// Parallelism: options.threads std::threads over fixed slabs of rows/nodes (slab_pool.h;
// the slabs do not depend on the thread count); results are bit-identical for any thread
// count.
// Thread-safety: SolveReachableTube is reentrant; the caller must not touch *values during
// the call. The RunContext callbacks run on the calling thread.
#ifndef PKBARRIER_LEVELSET_LEVEL_SET_SOLVER_H_
#define PKBARRIER_LEVELSET_LEVEL_SET_SOLVER_H_

#include <limits>
#include <string>
#include <vector>

#include "pkbarrier/levelset/derivatives.h"
#include "pkbarrier/levelset/grid.h"
#include "pkbarrier/levelset/hamiltonian.h"
#include "pkbarrier/levelset/numerical_hamiltonian.h"
#include "pkbarrier/levelset/time_integration.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"

namespace pkbarrier::levelset {

enum class ConvergenceCriterion {
  kNone,          // always run to the horizon
  kValueChange,   // max |ΔV| over a window ≤ convergence_tolerance × window length
  kZeroLevelSet,  // the set {V ≤ 0} unchanged over a window
};
const char* ConvergenceCriterionToString(ConvergenceCriterion c);  // "none", "value_change", "zero_level_set"
bool StringToConvergenceCriterion(const std::string& name, ConvergenceCriterion* c);

enum class Termination {
  kHorizon,     // reached options.horizon
  kConverged,   // the convergence criterion held before the horizon
  kCancelled,   // the RunContext's token fired (values hold the last completed step)
  kCflFailure,  // a non-finite rate or value, or max_steps exhausted (the step collapsed)
};
const char* TerminationToString(Termination t);  // "horizon", "converged", "cancelled", "cfl_failure"
bool StringToTermination(const std::string& name, Termination* t);

struct LevelSetOptions {
  // Spatial derivative scheme. WENO5 is the accurate default; ENO2 is about 2× cheaper;
  // upwind1 is too diffusive for thin targets (issue 4's guidance).
  SpatialScheme spatial = SpatialScheme::kWeno5;
  // TVD Runge–Kutta order; RK3 matches WENO5, RK2 is enough for ENO2.
  TimeScheme time = TimeScheme::kRk3;
  // Lax–Friedrichs dissipation: kGlobal is the robust default, kLocal is sharper.
  Dissipation dissipation = Dissipation::kGlobal;
  // CFL number in (0, 1]: Δτ = cfl / max Σ α_i/Δx_i. Lower it if values oscillate.
  double cfl = 0.75;
  // Backward horizon T > 0 (game time units, e.g. s): integrate τ from 0 to T.
  double horizon = 1.0;
  // Stop early when converged in τ (see the header comment); kNone runs to the horizon.
  ConvergenceCriterion convergence = ConvergenceCriterion::kNone;
  // Length of the convergence window, > 0 (time units). Shorter windows detect earlier but
  // may stop on a slow creep; for kZeroLevelSet it must exceed the time the front needs to
  // cross a cell (≈ min_i Δx_i / front speed), or a moving front looks converged.
  double convergence_window = 0.1;
  // For kValueChange: the largest |∂V/∂τ| (value units per time unit), ≥ 0, still counted
  // as converged.
  double convergence_tolerance = 1e-3;
  // Worker threads, ≥ 0; 0 = std::thread::hardware_concurrency(). Results do not depend on it.
  int threads = 0;
  // Limit on time steps, ≥ 1; exhausting it before the horizon is a kCflFailure.
  long max_steps = 1000000;
  // Cap on Δτ, ≥ 0 (time units); 0 = none. A cap below the CFL step makes the step fixed:
  // two runs whose CFL steps differ (e.g. a 5-D solve and the 3-D solve of one of its
  // slices) then take the same steps, which is what an exact reduction check needs.
  double max_step = 0.0;

  // Names the field, its value and the violated rule.
  bool IsValid(std::string* error) const;
};

struct LevelSetSummary {
  Status status = Status::kOk;  // kOk (horizon, converged), kCancelled, kSolverFailure (cfl_failure)
  Termination termination = Termination::kHorizon;
  std::string message;
  double t_reached = 0.0;  // τ of the returned values
  bool converged = false;
  double converged_at = std::numeric_limits<double>::quiet_NaN();  // τ at convergence, if converged
  long steps = 0;          // time steps taken
};

// Evolves *values (grid.size() entries, on input l(x) or a V from an earlier call, which
// then continues from that τ) by ∂V/∂τ = min(0, H) up to options.horizon or convergence.
// Throws std::invalid_argument for invalid options, hamiltonian.dims() != grid.dims(), a
// values size mismatch, or a dimension with fewer nodes than the scheme's ghost width + 1.
LevelSetSummary SolveReachableTube(const Grid& grid, const Hamiltonian& hamiltonian,
                                   const LevelSetOptions& options, const RunContext& context,
                                   std::vector<double>* values);

// Number of nodes with V ≤ 0 (times grid.CellVolume(): the capture set's measure).
std::size_t CountNonPositive(const std::vector<double>& values);

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_LEVEL_SET_SOLVER_H_
