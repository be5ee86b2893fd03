// The variable-velocity (VV) game (thesis ch. VI, Appendix A; SPEC §1, §2, §5;
// derivations in docs/VARIABLE_VELOCITY.md).
//
// State layout: the CV layout of game.h extended by the speeds,
//   x[0..3] = x1..x4  as in game.h (ft, ft, rad, rad)
//   x[4]    = x5      P's speed V_p, ft/s
//   x[5]    = x6      E's speed V_e, ft/s
// and the costates λ[0..5] = λ1..λ6. Dynamics (6-1, corrected as in SPEC §2):
//   ẋ1 = x5 cos x3 − x6 cos x4,   ẋ2 = x5 sin x3 − x6 sin x4,
//   ẋ3 = g u_p / x5,              ẋ4 = g u_e / x6,
//   ẋ5 = (g/W_p)(T_p(x5) − D_p(x5, u_p)),   ẋ6 = (g/W_e)(T_e(x6) − D_e(x6, u_e)),
// with D = A3 V² + A4 (u²+1)/V² + A5 (u²+1)²/V⁶ and |u| ≤ u_max(V): the
// bound now moves with the speed. H = λᵀ f is not linear in u (drag grows with u²).
//
// Optimal controls. For one player write s = −1 for P (minimiser), +1 for E
// (maximiser), λ_ψ its heading costate (λ3 / λ4), λ_V its speed costate (λ5 / λ6) and
// κ = s λ_V. H restricted to that player's control is
//   h(u) = λ_ψ g u / V − λ_V (g/W) D(V, u) + (terms without u),
// and s·h is concave in u when κ > 0 (and the drag is strictly convex in u), linear or
// convex otherwise. Hence:
//   κ > 0: the interior root of H_u = 0 (the cubic 6-4/6-5 re-derived, one real root),
//          or the bound |u| = u_max(V) when that root lies beyond it;
//   κ ≤ 0: a bound, u = s u_max sgn(λ_ψ), as in the CV game (3-7, 5-5, 5-6).
// Both cases are captured by two continuous switching margins (≥ 0 ⇔ that bound is
// optimal), used as root functions so a bound is entered or left at a located event:
//   m_up  =  s λ_ψ g/V − κ⁺ (g/W) D_u(V, u_max),
//   m_low = −s λ_ψ g/V − κ⁺ (g/W) D_u(V, u_max),   κ⁺ = max(κ, 0).
//
// Costates λ̇ = −∂H*/∂x with H* the saddle value. On a bound u = ±u_max(V), so
// ∂H*/∂V = H_V ± H_u u_max'(V): the bound's slope enters λ̇5, λ̇6 (the thesis's 6-2
// omits it; without it H drifts while a player is lift-limited on its bound).
//
// All functions are pure and thread-safe.
#ifndef PKBARRIER_VV_GAME_H_
#define PKBARRIER_VV_GAME_H_

#include <algorithm>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "pkbarrier/aircraft.h"
#include "pkbarrier/game.h"
#include "pkbarrier/target.h"

namespace pkbarrier {

using VvState = Eigen::Matrix<double, 6, 1>;
using VvCostate = Eigen::Matrix<double, 6, 1>;

// One player: its own aircraft (weight, thrust law, drag polar, lift limit) and turn
// limit. Immutable after construction; thread-safe to share.
class VvPlayer {
 public:
  explicit VvPlayer(const AircraftModel& aircraft, const TurnLimit& turn_limit = {});

  const AircraftModel& aircraft() const { return aircraft_; }
  const TurnLimit& turn_limit() const { return turn_limit_; }

  // u_max(V) (A-13 with the limit of game.h's TurnLimit) and its slope du_max/dV,
  // 1/(ft/s); the slope is the one-sided value for V above a kink.
  double MaxTurnControl(double v) const;
  double MaxTurnControlSlope(double v) const;
  // The speed where u_max(V) has a kink (n_lift(V) = pilot limit, the "corner speed"),
  // ft/s; empty when the limit has no kink (a fixed load-factor or turn-rate limit).
  std::optional<double> CornerSpeed() const;

  // Drag D(V, u) (A-18, lb) and its partial derivatives: D_V (lb/(ft/s)), D_u, D_uu (lb).
  double Drag(double v, double u) const { return aircraft_.Drag(v, u); }
  double DragSpeedDerivative(double v, double u) const;
  double DragControlDerivative(double v, double u) const;
  double DragControlSecondDerivative(double v, double u) const;
  // T(V) (A-2, lb) and dT/dV (lb/(ft/s)).
  double Thrust(double v) const { return aircraft_.Thrust(v); }
  double ThrustSlope() const { return aircraft_.parameters().thrust_c_lb_per_ft_s; }
  double WeightLb() const { return aircraft_.parameters().weight_lb; }

  // False when T ≡ 0 and D ≡ 0, i.e. V̇ ≡ 0 (the reduction to the CV game).
  bool HasSpeedDynamics() const;
  // True when D is strictly convex in u (A4 > 0 or A5 > 0): only then can H_u = 0 have
  // an interior root.
  bool DragConvexInControl() const { return aircraft_.A4() > 0.0 || aircraft_.A5() > 0.0; }

  // The unconstrained root of H_u = 0 for this player (the cubic (6-4)/(6-5) re-derived):
  //   4A5 u³ + (4A5 + 2A4 V⁴) u − λ_ψ W V⁵ / λ_V = 0,
  // the g of H_u cancels. Its left side is strictly increasing in u, so the real root is
  // unique; solved by Newton's method from a start above |u*| (monotone, to round-off).
  // Requires DragConvexInControl() and λ_V ≠ 0; returns ±inf when the root overflows.
  // Same as VvInteriorCubic(*this, v).Root(lambda_heading, lambda_speed).
  double InteriorControl(double v, double lambda_heading, double lambda_speed) const;

 private:
  AircraftModel aircraft_;
  TurnLimit turn_limit_;
};

// VvPlayer::InteriorControl in two parts: the cubic a u³ + b u = c's coefficients that depend
// on the speed V only, built once per speed, and the root per (λ_ψ, λ_V). The level-set kernel builds it once per line; every path (trajectory,
// Hamiltonian, line) solves the cubic through Root, so all agree bit for bit.
struct VvInteriorCubic {
  VvInteriorCubic(const VvPlayer& player, double v_ft_s);
  // The root u (dimensionless) of u³ + p u = c/a (of b u = c when A5 = 0); ±inf when it overflows.
  double Root(double lambda_heading, double lambda_speed) const;
  double a, b;         // 4A5, 4A5 + 2A4 V⁴: lb (ft/s)⁶
  double p;            // b/a, dimensionless
  double c_per_ratio;  // W V⁵, lb (ft/s)⁵: c = (λ_ψ/λ_V) W V⁵ with λ_ψ/λ_V in ft/s
};

// A fully resolved VV game. The end speeds are those of the end points (x5(t_f),
// x6(t_f)); the CV end points at these speeds are the VV end points (SPEC §5).
// Cheap to copy, immutable by convention, thread-safe to share.
struct VvGame {
  VvGame(const VvPlayer& pursuer_player, const VvPlayer& evader_player)
      : pursuer(pursuer_player), evader(evader_player) {}

  VvPlayer pursuer;
  VvPlayer evader;
  double pursuer_speed_tf_ft_s = 850.0;  // x5(t_f)
  double evader_speed_tf_ft_s = 780.0;   // x6(t_f)
  double gravity_ft_s2 = kGravityFtS2;
  TerminalContour target;

  // Names the first violated field and rule (end speeds finite, > 0 and valid for
  // their aircraft; turn limits physical at the end speeds; the target as CvGame's).
  bool IsValid(std::string* error) const;
};

// The thesis's chapter VI case: both F-4E (defaults of SPEC §1) at 20,000 ft, end speeds
// V_p = 850, V_e = 780 ft/s, a = 2000 ft.
VvGame ChapterSixGame();

// The CV game frozen at the end speeds: its end points, with λ5 = λ6 = 0, are the VV
// end points (the thesis, ch. IV "Variable Velocity Model"; SPEC §5).
CvGame TerminalCvGame(const VvGame& game);
// (x1..x4, V_p, V_e) and (λ1..λ4, 0, 0).
VvState ToVvState(const State& x, double pursuer_speed_ft_s, double evader_speed_ft_s);
VvCostate ToVvCostate(const Costate& lambda);

// A player's control arc: on a bound, interior (H_u = 0), or P's singular arc u_p = 0
// (exists only where P's H is linear in u_p, i.e. no drag: see vv/backward.h).
enum class VvControlArc { kUpper, kLower, kInterior, kSingular };
const char* VvControlArcToString(VvControlArc arc);

// The players' controls u_p, u_e (game.h's Controls) and the arcs they are flown on.
struct VvControls : Controls {
  VvControlArc pursuer_arc = VvControlArc::kUpper;
  VvControlArc evader_arc = VvControlArc::kUpper;
};

// cos and sin of the headings x3, x4: computed once when a right-hand side needs both
// VvDynamics and VvCostateRate (the overloads taking it give identical results).
struct VvHeadingTrig {
  explicit VvHeadingTrig(const VvState& x);
  double c3, s3, c4, s4;
};

// Equations of motion (6-1 corrected).
VvState VvDynamics(const VvGame& game, const VvState& x, double u_p, double u_e);
VvState VvDynamics(const VvGame& game, const VvState& x, double u_p, double u_e, const VvHeadingTrig& trig);
// H = λᵀ f.
double VvHamiltonian(const VvGame& game, const VvState& x, const VvCostate& lambda, double u_p,
                     double u_e);
// ∂H/∂u_p and ∂H/∂u_e; ∂²H/∂u_p² and ∂²H/∂u_e² (the second-order checks 6-6).
Controls VvHamiltonianControlGradient(const VvGame& game, const VvState& x, const VvCostate& lambda,
                                      double u_p, double u_e);
Controls VvHamiltonianControlCurvature(const VvGame& game, const VvState& x,
                                       const VvCostate& lambda, double u_p, double u_e);

// −H_x at fixed controls (6-2 re-derived):
//   λ̇1 = λ̇2 = 0, λ̇3 = x5(λ1 sin x3 − λ2 cos x3), λ̇4 = x6(−λ1 sin x4 + λ2 cos x4),
//   λ̇5 = −λ1 cos x3 − λ2 sin x3 + λ3 g u_p/x5² − λ5 (g/W_p)(T_p' − D_p,V),
//   λ̇6 =  λ1 cos x4 + λ2 sin x4 + λ4 g u_e/x6² − λ6 (g/W_e)(T_e' − D_e,V).
VvCostate VvCostateRateFixedControls(const VvGame& game, const VvState& x, const VvCostate& lambda,
                                     double u_p, double u_e);
VvCostate VvCostateRateFixedControls(const VvGame& game, const VvState& x, const VvCostate& lambda,
                                     double u_p, double u_e, const VvHeadingTrig& trig);
// λ̇ = −∂H*/∂x along an optimal arc: the above plus, on a bound arc, −H_u · (±u_max'(V))
// in λ̇5 / λ̇6 (the bound is a function of the speed).
VvCostate VvCostateRate(const VvGame& game, const VvState& x, const VvCostate& lambda,
                        const VvControls& controls);
VvCostate VvCostateRate(const VvGame& game, const VvState& x, const VvCostate& lambda,
                        const VvControls& controls, const VvHeadingTrig& trig);

// The switching margins of the header comment: ≥ 0 ⇔ that bound is the player's optimum.
struct VvSwitchingMargins {
  double pursuer_upper = 0.0, pursuer_lower = 0.0;
  double evader_upper = 0.0, evader_lower = 0.0;
};
VvSwitchingMargins VvMargins(const VvGame& game, const VvState& x, const VvCostate& lambda);

// The control a player flies on `arc` (u_max, −u_max, the interior root, or 0).
double VvArcControl(const VvGame& game, const VvState& x, const VvCostate& lambda, bool pursuer,
                    VvControlArc arc);
// The pointwise saddle-point controls (P minimises, E maximises H over |u| ≤ u_max(V)),
// arcs chosen from the signs of the margins. Where a margin is exactly zero the bound
// wins (the arcs agree there). Used for checks; the integrator follows located events.
VvControls VvOptimalControls(const VvGame& game, const VvState& x, const VvCostate& lambda);
// One player's optimum from its own costates, the law VvOptimalControls applies to each
// player (and the level-set Hamiltonian, levelset/vv_game_hamiltonian.h, at every node):
// `at` holds what depends on the speed only (computed once per speed), minimiser = P.
struct VvPlayerAtSpeed {
  VvPlayerAtSpeed(const VvPlayer& player, double gravity_ft_s2, double v_ft_s);
  const VvPlayer* player;
  double v, gravity, u_max, drag_control_derivative_at_max;
  VvInteriorCubic interior;  // the interior root's constants at v
};
struct VvPlayerControl {
  double u = 0.0;
  VvControlArc arc = VvControlArc::kUpper;
};
VvPlayerControl VvPlayerOptimalControl(const VvPlayerAtSpeed& at, bool minimiser, double lambda_heading,
                                       double lambda_speed);

// The two steps of VvPlayerOptimalControl's law, inline (plain doubles, no branches) so that
// a loop over many nodes at one speed vectorises (levelset/vv_game_hamiltonian.cc):
// the switching margins of the header comment, s = −1 (P) or +1 (E), g in ft/s², V in ft/s,
// W in lb, D_u(V, u_max) in lb:
//   upper =  s λ_ψ g/V − κ⁺ (g/W) D_u(V, u_max),   lower = −s λ_ψ g/V − κ⁺ (g/W) D_u(V, u_max);
struct VvMarginPair {
  double upper, lower;
};
inline VvMarginPair VvControlMargins(double s, double lambda_heading, double lambda_speed, double gravity, double v,
                                     double weight_lb, double drag_control_derivative_at_max) {
  const double kappa_plus = std::max(s * lambda_speed, 0.0);
  const double turn = s * lambda_heading * gravity / v;
  const double drag = kappa_plus * gravity / weight_lb * drag_control_derivative_at_max;
  return {turn - drag, -turn - drag};
}
// and the arc they select: the upper bound if its margin is ≥ 0 (and ≥ the lower one), else
// the lower bound if its margin is ≥ 0, else the interior root when one can exist
// (interior_possible: s λ_V > 0 and the drag convex in u), else the bound of the larger margin.
// Two predicates (& and | rather than && and ||: no branches, the same values).
inline bool VvUpperBoundOptimal(const VvMarginPair& m) { return (m.upper >= 0.0) & (m.upper >= m.lower); }
inline bool VvInteriorChosen(const VvMarginPair& m, bool interior_possible) {
  return !VvUpperBoundOptimal(m) & !(m.lower >= 0.0) & interior_possible;
}
// When the interior root is not chosen: +u_max (true) or −u_max (false).
inline bool VvUpperBoundChosen(const VvMarginPair& m) {
  return VvUpperBoundOptimal(m) | (!(m.lower >= 0.0) & (m.upper >= m.lower));
}

// H* = H at VvOptimalControls.
double VvOptimalHamiltonian(const VvGame& game, const VvState& x, const VvCostate& lambda);

// λ2 x1 − λ1 x2 + λ3 + λ4: constant along every extremal, 0 at the end points (the
// speeds are rotation invariant, so game.h's invariant carries over unchanged).
double VvRotationInvariant(const VvState& x, const VvCostate& lambda);

// Mirror about the p axis: (x1, −x2, −x3, −x4, x5, x6), (λ1, −λ2, −λ3, −λ4, λ5, λ6).
VvState VvMirrorState(const VvState& x);
VvCostate VvMirrorCostate(const VvCostate& lambda);

// Influence functions in the E-body frame (p, q, ψ, rotation) and on the speeds:
// ΔJ̄ = λ_p Δp + λ_q Δq + λ_ψ Δψ + λ5 ΔV_p + λ6 ΔV_e (C-20 extended).
struct VvEBodyCostate {
  EBodyCostate position_heading;
  double lambda_pursuer_speed = 0.0;  // λ5, per ft/s
  double lambda_evader_speed = 0.0;   // λ6, per ft/s
};
VvEBodyCostate ToVvEBodyCostate(const VvState& x, const VvCostate& lambda);

// Mach number of a speed at the game's altitude (the pursuer's atmosphere).
double MachNumber(const AircraftModel& aircraft, double speed_ft_s);

}  // namespace pkbarrier

#endif  // PKBARRIER_VV_GAME_H_
