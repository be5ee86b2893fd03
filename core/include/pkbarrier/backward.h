// Backward integration of states and costates of the CV game with SUNDIALS CVODE
// (thesis ch. V; SPEC §4; DESIGN "CVODE 6.4").
//
// Time runs from t_f = 0 down to negative t. The right-hand side reads the current
// control arc (P: +u_pmax, −u_pmax or singular u_p = 0; E: ±u_emax); CVODE's root
// finding locates the zeros of the switching functions λ3 and λ4, the integrator
// flips the arc there and restarts with CVodeReInit. sgn() never appears inside the
// right-hand side. Adams–Moulton with the fixed-point nonlinear solver (non-stiff).
// The trajectory it returns speaks trajectory.h's vocabulary, shared with the VV game.
#ifndef PKBARRIER_BACKWARD_H_
#define PKBARRIER_BACKWARD_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pkbarrier/game.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"
#include "pkbarrier/trajectory.h"

namespace pkbarrier {

// P's control arc. kSingular is the straight dash u_p = 0 on a singular arc (5-11).
enum class PursuerArc { kPositive, kNegative, kSingular };
const char* PursuerArcToString(PursuerArc arc);

// A rectangle in the E-body (p, q) plane, ft.
struct PqBox {
  double p_min_ft = -30000.0, p_max_ft = 30000.0;
  double q_min_ft = -30000.0, q_max_ft = 30000.0;
};

// A singular arc entered at `enter_time_s` (≤ 0; typically the tangency time found by
// the singular-arc search), flown for `dwell_s`, then left with u_p = exit_sign · u_pmax.
struct SingularArcPlan {
  double enter_time_s = 0.0;
  double dwell_s = 0.0;
  int exit_sign = +1;
};

struct BackwardOptions {
  // CVODE relative tolerance. 1e-10 keeps |H| ≲ 1e-9 of its scale over 60 s.
  double rtol = 1e-10;
  // Absolute tolerances per kind of component (positions ft, headings rad,
  // costates in their units ~1e-4): chosen ~1e-12 of each component's scale.
  double atol_position_ft = 1e-8;
  double atol_heading_rad = 1e-12;
  double atol_costate = 1e-16;
  // Backward game-time horizon, s (> 0): integrate to t = −horizon_s.
  double horizon_s = 60.0;
  // Stop at the k-th crossing of q = 0 (the p axis); 0 = never.
  int stop_at_q_crossing = 0;
  // Stop at the k-th maximum of λ3 in backward time; 0 = never (the tangency search).
  int stop_at_lambda3_maximum = 0;
  // The analysis domain in (p, q): leaving it stops the trajectory with
  // Status::kOutOfDomain and a message naming the side.
  std::optional<PqBox> box;
  // Dense output spacing, s; 0 = samples only at t_f, events and the final point.
  double sample_spacing_s = 0.1;
  // Limit on CVODE steps for the whole trajectory (CVODE's own default of 500 per output
  // is far too small for long horizons); reaching it is a kSolverFailure, not a hang.
  long max_steps = 200000;
  // When false, P's arc never switches (used by the tangency search); λ3's extrema
  // are still reported.
  bool pursuer_switching = true;
  std::optional<SingularArcPlan> singular_arc;

  bool IsValid(std::string* error) const;
};

// A CV trajectory (trajectory.h): its points carry the controls of their arc.
struct CvPointFields {
  double u_p = 0.0, u_e = 0.0;  // controls on the arc that reaches this point (±u_max or 0)
};
using TrajectoryPoint = BasicTrajectoryPoint<State, Costate, CvPointFields>;
using TrajectoryEvent = BasicTrajectoryEvent<TrajectoryPoint>;
using Trajectory = BasicTrajectory<TrajectoryPoint>;

// Integrates backward from (x(t_f), λ(t_f)) with the given initial arcs (those of
// t_f⁻, see TerminalControls). Owns one SUNContext and one CVODE instance, reused
// across calls. Not thread-safe: use one per thread.
class BackwardIntegrator {
 public:
  BackwardIntegrator();
  ~BackwardIntegrator();
  BackwardIntegrator(const BackwardIntegrator&) = delete;
  BackwardIntegrator& operator=(const BackwardIntegrator&) = delete;

  Trajectory Integrate(const CvGame& game, const State& x_tf, const Costate& lambda_tf,
                       const Controls& controls_tf, const BackwardOptions& options,
                       const RunContext& run = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: one integration with a temporary integrator.
Trajectory IntegrateBackward(const CvGame& game, const State& x_tf, const Costate& lambda_tf,
                             const BackwardOptions& options, const RunContext& run = {});

}  // namespace pkbarrier

#endif  // PKBARRIER_BACKWARD_H_
