// The dispersal-surface point x_DS on the p axis for the VV game and its influence
// functions (thesis ch. VI, Fig 11; the reasoning of ch. V and Appendix C; SPEC §4, §5).
//
// As in ch. V, a trajectory and its mirror image meet on the p axis with equal states
// when the relative heading x3 − x4 is 0 there; the mirror keeps the speeds x5, x6, so
// the two extra states agree automatically and the condition is the same: q = 0 and
// ψ = 0 at the first crossing.
//
// What carries over and what does not (docs/VARIABLE_VELOCITY.md):
// - With V̇ ≡ 0 for both players (no thrust, no drag) the VV game *is* the CV game at the
//   end speeds, H is linear in the controls, and P has the singular arc of ch. V with
//   its free switch time. Method kSingularArc: the ch. V search (dispersal.h) on
//   TerminalCvGame gives ν*, the tangency time, the dwell and the exit sign; the two
//   trajectories are then integrated by the VV integrator (which also yields λ5, λ6,
//   the speed influence functions).
// - With drag, H is strictly convex in u_p wherever λ5 < 0, the control is unique and
//   continuous through λ3 = 0 (the interior root of the cubic), so there is no singular
//   arc and no free switch time: the family of optimal trajectories from the end
//   points is one-parameter (ν per branch). Method kNuSearch: F(ν) = ψ at the first
//   q = 0 crossing, bracketed on a ν grid (brackets across the ±π wrap and across a
//   jump of the crossing rejected) and refined with Brent. Trajectories that leave the
//   speed validity before crossing give no sample.
#ifndef PKBARRIER_VV_DISPERSAL_H_
#define PKBARRIER_VV_DISPERSAL_H_

#include <string>
#include <vector>

#include "pkbarrier/dispersal.h"
#include "pkbarrier/vv/backward.h"

namespace pkbarrier {

enum class VvDispersalMethod { kSingularArc, kNuSearch };
const char* VvDispersalMethodToString(VvDispersalMethod method);

struct VvDispersalOptions {
  // kSingularArc: the ch. V search settings (its `integration` is replaced by
  // `integration.common` below, so both methods integrate alike).
  DispersalOptions singular_arc;
  // kNuSearch: the ν interval (the thesis explored −3 ≤ ν ≤ 0.4) and its grid; a root of
  // F is refined to nu_tolerance. Finer grids only matter where F has roots closer than
  // the grid step.
  double nu_min = -3.0;
  double nu_max = 0.4;
  int nu_samples = 341;
  double nu_tolerance = 1e-12;
  // Crossings within this time of t_f are the end point's own neighbourhood (an end
  // point at the front vertex of the contour is on the p axis with ψ = 0: that is
  // x_PB's geometry, not a dispersal point), s.
  double min_crossing_time_s = 0.5;
  // Backward horizon of the searches, s.
  double search_horizon_s = 60.0;
  // Integration settings; horizon and stops are set by the searches. The dense samples
  // of the two reported trajectories use integration.common.sample_spacing_s.
  VvBackwardOptions integration;
  EndPointOptions end_points;

  bool IsValid(std::string* error) const;
};

// One root of F found by the ν search.
struct VvDispersalCandidate {
  double nu = 0.0;
  int branch = 0;
  double theta_rad = 0.0;
  double t0_s = 0.0;
  double p_ft = 0.0;
  double relative_heading_rad = 0.0;  // |ψ| at the refined root
  bool end_point_spurious = false;
};

// The VV result: the fields of every x_DS result (dispersal.h: end point, trajectories,
// λ(t0) — here with λ5, λ6, the speed influence functions) and how it was found.
struct VvDispersalResult : BasicDispersalResult<VvTrajectory, VvEBodyCostate> {
  VvDispersalMethod method = VvDispersalMethod::kNuSearch;
  DispersalResult singular_arc;                  // kSingularArc: the ch. V search's result
  std::vector<VvDispersalCandidate> candidates;  // kNuSearch: every root of F
  double nu = 0.0;                               // of the end point (at the end speeds)
  double t0_s = 0.0;
  double p_ft = 0.0, q_ft = 0.0;
  double relative_heading_rad = 0.0;
  VvState x_ds;  // x(t0) on trajectory 1
};

// Chooses the method from the game (kSingularArc iff neither player has speed dynamics
// and P's H is linear in u_p) and finds x_DS. Invalid options or game throw
// std::invalid_argument; no answer is a status (kNoSolution with the reason).
VvDispersalResult FindVvDispersalPoint(const VvGame& game, const VvDispersalOptions& options = {},
                                       const RunContext& run = {});

}  // namespace pkbarrier

#endif  // PKBARRIER_VV_DISPERSAL_H_
