// The variable-velocity dispersal point followed in the strength of the speed dynamics
// (issue 14 item 4; docs/VARIABLE_VELOCITY.md §5c). Thrust and drag are scaled by
// ε ∈ [0, 1]: V̇ = ε (g/W)(T − D), i.e. every thrust and drag-polar
// coefficient times ε, the lift limit and the pilot's load limit unchanged, so u_max(V)
// is the same at every ε. ε = 0 is the constant-velocity game at the end speeds (its
// x_DS is ch. V's, p = −2323.26 ft, by the singular-arc method); ε = 1 is ch. VI.
//
// The continuation follows one co-heading q = 0 root of the ν family (the search of
// vv/dispersal.h: F(ν) = ψ at a q = 0 crossing of the trajectory from the upper-half-plane
// end point of multiplier ν) from ε_from towards ε_to in steps: a secant predictor in ε
// for ν, then Brent in a bracket around the prediction that grows until ψ changes sign,
// with the crossing followed by its time (the one nearest the previous root's t0), not
// its index, so that crossings appearing or vanishing elsewhere do not switch the root.
// A step whose root is not found is halved down to a minimum; there the branch ends, and
// the result says why (no sign change within the widest bracket; the sign changes by a
// jump of ψ, not through zero; the trajectory stopped: its termination; cancelled).
//
// Cost: each step takes about 20–60 backward integrations (each of up to horizon_s of
// flight, ~1–5 ms). Deterministic; not thread-safe per call (one integrator inside).
#ifndef PKBARRIER_VV_CONTINUATION_H_
#define PKBARRIER_VV_CONTINUATION_H_

#include <string>
#include <vector>

#include "pkbarrier/endpoints.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/vv/backward.h"
#include "pkbarrier/vv/game.h"

namespace pkbarrier {

// `game` with thrust and drag scaled by `epsilon` (≥ 0; 1 leaves it as it is). Throws
// std::invalid_argument for a negative or non-finite ε.
VvGame ScaleSpeedDynamics(const VvGame& game, double epsilon);

struct VvContinuationOptions {
  double epsilon_step = 0.005;      // the first step in ε (signed by the direction)
  double min_epsilon_step = 1e-4;   // a step that fails is halved down to this
  double max_epsilon_step = 0.02;   // a step that succeeds is doubled up to this
  double first_bracket_nu = 1e-7;   // the bracket's half width around the prediction
  int bracket_doublings = 14;       // … doubled at most this often (then ±1.6e-3)
  double nu_tolerance = 1e-12;      // Brent's tolerance in ν
  double root_tolerance_rad = 1e-6; // |ψ| at a root; more is a jump, not a root
  double min_crossing_time_s = 0.5; // crossings nearer t_f are the end point's own
  VvBackwardOptions integration;    // horizon_s: how far back a crossing may lie
  EndPointOptions end_points;
  VvContinuationOptions();
};

// A root of the branch at one ε.
struct VvBranchPoint {
  double epsilon = 0.0;
  double nu = 0.0;          // the end point's multiplier
  double theta_rad = 0.0;   // its contour angle (upper half plane)
  double t0_s = 0.0;        // the crossing's time (< 0)
  double p_ft = 0.0;        // x_DS on the p axis (q = 0, ψ = 0 within root_tolerance_rad)
  double residual_rad = 0.0;  // ψ at the refined root
  VvState x;                // x(t0)
  VvCostate lambda;         // λ(t0)
};

struct VvDispersalBranch {
  std::vector<VvBranchPoint> points;  // in the order followed; the start first
  bool reached_end = false;           // the last point is at epsilon_to
  // Where it stopped when it did not: the first ε at which no root was found (the last
  // point's ε plus the smallest step), and why.
  double lost_at_epsilon = 0.0;
  std::string lost_reason;
  int trajectories_integrated = 0;
};

// Follows the root at (epsilon_from, nu_start) — the rear end point of that ν (branch 0),
// its crossing near t0_start_s — to epsilon_to. `game` is the full game (ε = 1); the start root is refined first (a start
// that is not a root within the widest bracket ends the branch at once). Throws
// std::invalid_argument for ε outside [0, ∞) or invalid options.
VvDispersalBranch FollowVvDispersalRoot(const VvGame& game, double epsilon_from, double epsilon_to, double nu_start,
                                        double t0_start_s, const VvContinuationOptions& options = {},
                                        const RunContext& run = {});

}  // namespace pkbarrier

#endif  // PKBARRIER_VV_CONTINUATION_H_
