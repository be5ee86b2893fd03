// Backward integration of the VV game's states and costates with SUNDIALS CVODE
// (thesis ch. VI; SPEC §5; the control law of vv/game.h).
//
// Time runs from t_f = 0 down to negative t. CVODE integrates x1..x6 and λ3..λ6
// (λ1, λ2 are constant, as in the CV game, and are parameters of the right-hand side).
// Each player flies one control arc at a time — a bound u = ±u_max(V), the interior
// root of H_u = 0, or (P, only when its H is linear in u_p) the singular dash u_p = 0 —
// and the right-hand side reads the current arc, never a sign or a clip. CVODE's root
// finding locates where an arc stops being optimal (the switching margins of
// vv/game.h cross zero: a bound reached or left, or a bang-bang switch), where a speed
// crosses its aircraft's corner speed (u_max(V) has a kink there), where q = 0, where
// λ3 has an extremum, and where a speed leaves the model's validity (Mach > max_mach
// at the altitude, or below the minimum speed): the integrator changes the arc or stops
// there and restarts CVODE with CVodeReInit. Adams–Moulton with the fixed-point
// nonlinear solver, as backward.h; the trajectory speaks trajectory.h's vocabulary.
#ifndef PKBARRIER_VV_BACKWARD_H_
#define PKBARRIER_VV_BACKWARD_H_

#include <memory>
#include <string>
#include <vector>

#include "pkbarrier/backward.h"
#include "pkbarrier/trajectory.h"
#include "pkbarrier/vv/game.h"

namespace pkbarrier {

struct VvBackwardOptions {
  // Tolerances for x1..x4 and λ, horizon, stops, domain box, dense output spacing,
  // step limit, exactly as for the CV integrator. `pursuer_switching`,
  // `stop_at_lambda3_maximum` and `singular_arc` serve the singular-arc method and
  // need a pursuer whose H is linear in u_p (no u-dependent drag): IsValid says so
  // otherwise (checked against the game in Integrate).
  BackwardOptions common;
  // Absolute tolerance of the speeds x5, x6 (ft/s): ~1e-12 of their scale.
  double atol_speed_ft_s = 1e-9;
  // The slowest valid speed, ft/s; 0 = each aircraft's MinSpeed() (n_lift = 1, the
  // slowest level turn). The fastest is each aircraft's max_mach at the altitude.
  double min_speed_ft_s = 0.0;

  bool IsValid(std::string* error) const;
};

// A VV trajectory (trajectory.h; its events may be any EventKind, its termination
// kSpeedOutOfRange too): its points carry the controls with their arcs and the Mach
// numbers, its summary the residual of H_u = 0 and the speed ranges.
struct VvPointFields {
  VvControls controls;                           // on the arc that reaches this point
  double pursuer_mach = 0.0, evader_mach = 0.0;  // of x5, x6 at the altitude
};
using VvTrajectoryPoint = BasicTrajectoryPoint<VvState, VvCostate, VvPointFields>;
using VvTrajectoryEvent = BasicTrajectoryEvent<VvTrajectoryPoint>;
struct VvTrajectoryExtras {
  // max |H_u| / (|λ_ψ| g / V) over samples on interior arcs: ≈ 0 (H_u = 0 there).
  double max_interior_control_residual = 0.0;
  // The speeds' extremes over samples and events, ft/s.
  double min_pursuer_speed_ft_s = 0.0, max_pursuer_speed_ft_s = 0.0;
  double min_evader_speed_ft_s = 0.0, max_evader_speed_ft_s = 0.0;
};
using VvTrajectory = BasicTrajectory<VvTrajectoryPoint, VvTrajectoryExtras>;

// The controls at t_f⁻ for a VV end point: λ5 = λ6 = 0 there, so they are the CV ones
// (TerminalControls of endpoints.h) at the end speeds x5(t_f), x6(t_f).
Controls VvTerminalControls(const VvGame& game, const VvState& x, const VvCostate& lambda);

// Owns one SUNContext and CVODE instance, reused across calls. Not thread-safe: one
// per thread. Bad arguments (invalid options or game, non-finite input, a singular-arc
// option with a pursuer whose H is not linear in u_p) throw std::invalid_argument.
class VvBackwardIntegrator {
 public:
  VvBackwardIntegrator();
  ~VvBackwardIntegrator();
  VvBackwardIntegrator(const VvBackwardIntegrator&) = delete;
  VvBackwardIntegrator& operator=(const VvBackwardIntegrator&) = delete;

  // `controls_tf`: the arcs of t_f⁻ (their signs pick the bounds), see VvTerminalControls.
  VvTrajectory Integrate(const VvGame& game, const VvState& x_tf, const VvCostate& lambda_tf,
                         const Controls& controls_tf, const VvBackwardOptions& options,
                         const RunContext& run = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: one integration with a temporary integrator and VvTerminalControls.
VvTrajectory IntegrateVvBackward(const VvGame& game, const VvState& x_tf, const VvCostate& lambda_tf,
                                 const VvBackwardOptions& options, const RunContext& run = {});

}  // namespace pkbarrier

#endif  // PKBARRIER_VV_BACKWARD_H_
