// The constant-velocity (CV) game (thesis ch. II–V; SPEC §2–3).
//
// State layout, used everywhere in core/ (non-rotating frame fixed on the evader E):
//   x[0] = x1  P's position relative to E along the frame's first axis, ft
//   x[1] = x2  P's position relative to E along the second axis, ft
//   x[2] = x3  P's heading, rad
//   x[3] = x4  E's heading, rad
// and the costates λ[0..3] = λ1..λ4 conjugate to them. Controls u_p, u_e are the
// dimensionless level-turn controls of A-13 (turn rate ω = g u / V).
#ifndef PKBARRIER_GAME_H_
#define PKBARRIER_GAME_H_

#include <string>

#include <Eigen/Core>

#include "pkbarrier/aircraft.h"
#include "pkbarrier/target.h"

namespace pkbarrier {

using State = Eigen::Vector4d;
using Costate = Eigen::Vector4d;

// How a player's turn limit is given: by the aircraft model at its speed (default),
// or directly as a load-factor or turn-rate limit (an override for "what if" studies
// such as the thesis's ch. VII evader limited to 2.5 g).
struct TurnLimit {
  enum class Kind { kAircraftModel, kLoadFactor, kTurnRate };
  Kind kind = Kind::kAircraftModel;
  double value = 0.0;  // load factor (g, > 1) or turn rate (rad/s, > 0); unused otherwise
};
const char* TurnLimitKindToString(TurnLimit::Kind kind);

// u_max for a player flying at `speed_ft_s` under `limit`. Throws std::invalid_argument
// if the limit is not physical (load factor ≤ 1, turn rate ≤ 0).
double MaxTurnControlFor(const AircraftModel& aircraft, const TurnLimit& limit,
                         double speed_ft_s);

// A fully resolved CV game: speeds, control bounds, target. Cheap to copy, immutable
// by convention, thread-safe to share.
struct CvGame {
  double pursuer_speed_ft_s = 850.0;  // V_p
  double evader_speed_ft_s = 780.0;   // V_e
  double pursuer_u_max = 0.0;         // u_pmax
  double evader_u_max = 0.0;          // u_emax
  double gravity_ft_s2 = kGravityFtS2;
  TerminalContour target;

  double PursuerMaxTurnRate() const { return gravity_ft_s2 * pursuer_u_max / pursuer_speed_ft_s; }
  double EvaderMaxTurnRate() const { return gravity_ft_s2 * evader_u_max / evader_speed_ft_s; }
  // Names the first violated field and rule; returns true when every field is usable.
  bool IsValid(std::string* error) const;
};

// The thesis's chapter V case: F-4E at 20,000 ft, V_p = 850, V_e = 780 ft/s, a = 2000 ft.
CvGame ChapterFiveGame();

// Equations of motion (2-4 / 5-1).
State CvDynamics(const CvGame& game, const State& x, double u_p, double u_e);
// λ̇ = −H_x (5-2). Independent of the controls in the CV game.
Costate CvCostateRate(const CvGame& game, const State& x, const Costate& lambda);
// H = λᵀ f (3-6).
double CvHamiltonian(const CvGame& game, const State& x, const Costate& lambda, double u_p,
                     double u_e);

// Saddle-point controls (5-5, 5-6): u_p* = −u_pmax sgn(λ3), u_e* = u_emax sgn(λ4).
// Where a switching function is exactly zero the control is undetermined by it; these
// return 0 there (callers at t_f use the sign of λ̇, see endpoints.h).
struct Controls {
  double pursuer = 0.0;
  double evader = 0.0;
};
Controls CvOptimalControls(const CvGame& game, const Costate& lambda);
// min over u_p, max over u_e of H: λ1 ẋ1 + λ2 ẋ2 − |λ3| g u_pmax/V_p + |λ4| g u_emax/V_e.
double CvOptimalHamiltonian(const CvGame& game, const State& x, const Costate& lambda);

// The rotation invariant λ2 x1 − λ1 x2 + λ3 + λ4: the game is invariant under a common
// rotation of the frame, so this is constant along every extremal, and it is 0 at every
// admissible end point (it is λ's component along that rotation). A free check.
double CvRotationInvariant(const State& x, const Costate& lambda);

// Relative heading ψ = x3 − x4 wrapped to (−π, π].
double RelativeHeading(const State& x);

// Costates in the E-body frame (p, q, ψ, x4) via λ_new = Jᵀ λ with J = ∂x/∂(p, q, ψ, x4):
// λ_p = λ1 cos x4 + λ2 sin x4, λ_q = −λ1 sin x4 + λ2 cos x4, λ_ψ = λ3, and the x4
// component, which is the rotation invariant (≈ 0). Influence functions (Appendix C)
// for perturbations of (p, q, ψ).
struct EBodyCostate {
  double lambda_p = 0.0;
  double lambda_q = 0.0;
  double lambda_psi = 0.0;
  double lambda_rotation = 0.0;
};
EBodyCostate ToEBodyCostate(const State& x, const Costate& lambda);

// The mirror image about the p axis: (x1, −x2, −x3, −x4) and (λ1, −λ2, −λ3, −λ4).
State MirrorState(const State& x);
Costate MirrorCostate(const Costate& lambda);

}  // namespace pkbarrier

#endif  // PKBARRIER_GAME_H_
