// Closed-loop engagements of the constant-velocity game (issue 4, kind `simulate`): both
// aircraft fly at constant speed, each turning at a rate its strategy commands within
// |ω| ≤ ω_max, until P's state relative to E enters the terminal set (capture) or the
// horizon passes (escape).
//
// Frames. Earth frame: x, y (ft), headings h (rad, counter-clockwise from +x), ẋ = V cos h,
// ẏ = V sin h, ḣ = ω. E starts at the origin heading along +x, so the start state's E-body
// coordinates (capture_target.h) are P's earth coordinates: X, Y, heading ψ. The E-body state
// at any time is X = Δx cos h_e + Δy sin h_e, Y = −Δx sin h_e + Δy cos h_e, ψ = h_p − h_e
// (Δ = P − E), which obeys SPEC §6's Ẋ = Vp cos ψ − Ve + ω_e Y, Ẏ = Vp sin ψ − ω_e X.
//
// Integration: classical RK4 with a fixed step; each step's turn rates are evaluated once at
// its start and held over it (a sample-and-hold autopilot). A bang-bang law that switches
// back and forth (a singular arc, or noise in a numerical gradient) therefore chatters at
// the step rate instead of stalling an adaptive integrator.
//
// Strategies (turn-rate commands; "the other" aircraft is the opponent):
//   optimal       the saddle-point controls of the value function's gradient g = ∇V:
//                 ω_p = −ω_pmax sgn g_ψ, ω_e = ω_emax sgn(g_X Y − g_Y X − g_ψ)
//                 (levelset/cv_game_hamiltonian.h); needs a CaptureRegion.
//   hard_left     +ω_max;  hard_right −ω_max;  straight 0.
//   pure_pursuit  nose on the other aircraft: ω = sat(β/τ), β the bearing of the other
//                 aircraft from the own velocity, τ = pursuit_time_constant_s.
//   lead_pursuit  nose on the collision course against the other aircraft flying straight
//                 (sin(lead) = V_other sin θ / V_own, θ the other's velocity from the line
//                 of sight); pure pursuit when no collision course exists.
// sat clips to ±ω_max. For E, pursuit laws turn towards P (fighting back head-on).
//
// Units: ft, s, rad. Thread-safety: SimulateEngagement is reentrant; the region is read only.
#ifndef PKBARRIER_CAPTURE_ENGAGEMENT_H_
#define PKBARRIER_CAPTURE_ENGAGEMENT_H_

#include <string>
#include <vector>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/capture_target.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"
#include "pkbarrier/vv/game.h"

namespace pkbarrier::capture {

enum class Strategy { kOptimal, kHardLeft, kHardRight, kPurePursuit, kLeadPursuit, kStraight };
// "optimal", "hard_left", "hard_right", "pure_pursuit", "lead_pursuit", "straight"
const char* StrategyToString(Strategy strategy);
bool StringToStrategy(const std::string& name, Strategy* strategy);
inline constexpr Strategy kAllStrategies[] = {Strategy::kOptimal,     Strategy::kHardLeft,    Strategy::kHardRight,
                                             Strategy::kPurePursuit, Strategy::kLeadPursuit, Strategy::kStraight};

struct EngagementOptions {
  Strategy pursuer = Strategy::kOptimal;
  Strategy evader = Strategy::kOptimal;
  double horizon_s = 60.0;  // (0, 3600]
  double step_s = 0.01;     // (0, 1], horizon_s / step_s ≤ 1e7
  // Spacing of the returned samples, ≥ step_s (rounded to a whole number of steps).
  double sample_spacing_s = 0.1;
  // τ of the pursuit laws (s, > 0): the time in which they would null the bearing error.
  double pursuit_time_constant_s = 0.5;

  bool IsValid(std::string* error) const;
};

struct EBodyState {
  double x_ft = 0.0, y_ft = 0.0, psi_rad = 0.0;
};

struct EngagementSample {
  double t_s = 0.0;
  EBodyState ebody;
  double pursuer_x_ft = 0.0, pursuer_y_ft = 0.0, pursuer_heading_rad = 0.0;
  double evader_x_ft = 0.0, evader_y_ft = 0.0, evader_heading_rad = 0.0;
  // The turn rates held over the step that starts here (rad/s).
  double pursuer_turn_rate_rad_s = 0.0, evader_turn_rate_rad_s = 0.0;
  double target_function_ft = 0.0;  // l at the E-body state (≤ 0: in the terminal set)
  // The speeds (ft/s): constant in the CV game, the state's V_p, V_e in the VV game.
  double pursuer_speed_ft_s = 0.0, evader_speed_ft_s = 0.0;
};

struct EngagementResult {
  // kOk (captured or escaped), kCancelled; kOutOfDomain (VV only) when a speed left the
  // validity box (the value function's speed range, or MinSpeed … MaxSpeed without one): the
  // run stops at the last state inside it and message names the speed.
  Status status = Status::kOk;
  std::string message;
  bool captured = false;
  double capture_time_s = 0.0;  // when captured: l's zero crossing, interpolated within the step
  long steps = 0;
  std::vector<EngagementSample> samples;  // t = 0, every sample spacing, and the last state
};

// Throws std::invalid_argument for invalid options or target, a non-finite start, or an
// optimal strategy without a value function (value_function may be null otherwise).
EngagementResult SimulateEngagement(const levelset::CvGameParameters& game, const CaptureTarget& target,
                                    const CaptureRegion* value_function, const EBodyState& start,
                                    const EngagementOptions& options, const RunContext& context);

// The variable-velocity engagement (thesis ch. VI; levelset/vv_game_hamiltonian.h): the
// state (X, Y, ψ, V_p, V_e) evolves by the VV dynamics with each player's control u held over
// a step. Strategies as above, in terms of u: optimal = the VV saddle-point controls of the
// 5-D value function's gradient; hard_left/right = ±u_max(V); straight u = 0; the pursuit laws
// command a turn rate, saturated at ω_max(V) = g u_max(V)/V and flown as u = ω V / g.
// Throws as SimulateEngagement (value_function may be null unless a strategy is optimal).
EngagementResult SimulateVvEngagement(const VvGame& game, const CaptureTarget& target,
                                      const VvCaptureRegion* value_function, const EBodyState& start,
                                      double pursuer_speed_ft_s, double evader_speed_ft_s,
                                      const EngagementOptions& options, const RunContext& context);

}  // namespace pkbarrier::capture

#endif  // PKBARRIER_CAPTURE_ENGAGEMENT_H_
