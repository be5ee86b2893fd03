// The p-axis partition of the VV game (thesis ch. VI, "Dispersal Surfaces"; the CV
// partition of partition.h generalised; docs/VARIABLE_VELOCITY.md §5b).
//
// The thesis: the dispersal point on the p axis bounds the starting points on this axis,
// "however, even when q is set to zero in this way, the starting points from
// intersections on the p-axis are 4-dimensional" — (p, ψ, V_p, V_e). This is the
// parameter method of ch. V carried over: the optimal trajectories from the end points
// over a ν list (both branches of the upper half plane, spurious end points skipped, as
// in the CV partition), integrated backward with the VV integrator, each give their
// FIRST q = 0 crossing more than min_crossing_time_s before t_f (the same cut the VV
// dispersal search makes) as a 4-D point, and its mirror (ψ → −ψ, the speeds equal).
// Optionally the end speeds are swept too (the VV end points are the CV end points at
// any end speeds: the terminal set does not depend on them).
//
// What does not carry over:
// - There is no singular-arc family: with drag P's H is strictly convex in u_p wherever
//   λ5 < 0 (vv/dispersal.h), so the band is traced by the ν family alone. (With V̇ ≡ 0
//   the CV game's singular family exists but is not traced here: the ν-family crossings
//   then reproduce the CV partition's, those with from_singular_arc == false.)
// - Trajectories that leave the speed validity (out_of_domain) before crossing give no
//   point; they are counted.
// - x_DS bounds the interval only when it lies behind x_PB = +a (the CV front vertex
//   argument carries over: a terminal point with boresight on q = 0). When x_DS lies
//   ahead of x_PB (the chapter VI case: p = +11,898.6 ft) no interval is claimed: the
//   band is binned over the p range the crossings cover, interval_bounded_by_x_ds is
//   false, and there is no p–q projection.
#ifndef PKBARRIER_VV_PARTITION_H_
#define PKBARRIER_VV_PARTITION_H_

#include <string>
#include <vector>

#include "pkbarrier/endpoints.h"
#include "pkbarrier/partition.h"
#include "pkbarrier/vv/dispersal.h"

namespace pkbarrier {

// End speeds V_p(t_f), V_e(t_f), ft/s.
struct VvEndSpeeds {
  double pursuer_ft_s = 0.0;
  double evader_ft_s = 0.0;
};

// The band's ν list, bins and horizon as in the CV game (PartitionBandOptions, with its
// defaults); the bins cover the range of the header comment.
struct VvPartitionOptions : PartitionBandOptions {
  VvDispersalOptions dispersal;
  // The end-speed pairs whose end points trace the band; empty = the game's own pair
  // only. Each pair must be valid end speeds of the game (VvGame::IsValid).
  std::vector<VvEndSpeeds> end_speeds;
  // Dense output of the band trajectories (their max |H| covers these samples), s;
  // 0 = t_f, the events and the final point only.
  double band_sample_spacing_s = 0.0;

  bool IsValid(std::string* error) const;
};

// A VV crossing (t_s < −min_crossing_time_s): the 4-D starting point (p, ψ, V_p, V_e).
struct VvCrossingPoint : PAxisCrossing {
  double pursuer_speed_ft_s = 0.0;  // x5 at the crossing
  double evader_speed_ft_s = 0.0;   // x6 (the mirror keeps both)
  VvEndSpeeds end_speeds;           // x5, x6 at t_f of its end point
  double hamiltonian = 0.0;         // H at the crossing
  double max_abs_hamiltonian = 0.0; // of its trajectory (samples and events)
  bool ahead_of_x_ds = false;       // p ≥ x_DS
};

struct VvHeadingBandBin : HeadingBandBin {
  double pursuer_speed_min_ft_s = 0.0, pursuer_speed_max_ft_s = 0.0;
  double evader_speed_min_ft_s = 0.0, evader_speed_max_ft_s = 0.0;
};

// The fields of every p-axis partition (partition.h; crossings_outside_interval and the
// projection only when the interval is bounded) and the VV accounting.
struct VvPartitionResult : BasicPartitionResult<VvDispersalResult, VvCrossingPoint, VvHeadingBandBin> {
  double x_ds_p_ft = 0.0;
  // Computed crossings (mirrors not counted) behind (p < x_DS) and ahead of x_DS.
  int crossings_behind_x_ds = 0;
  int crossings_ahead_of_x_ds = 0;
  // Band trajectories without a point: left the speed validity (or the domain) before
  // crossing; reached the horizon without crossing; failed in the solver.
  int trajectories_out_of_domain = 0;
  int trajectories_without_crossing = 0;
  int trajectories_failed = 0;
};

// `dispersal` and `band_end_points`, when given, are reused instead of recomputed: they
// must be FindVvDispersalPoint(game, options.dispersal) and FindEndPoints(
// TerminalCvGame(game), options.band_nus, options.dispersal.end_points) (the latter is
// used for the game's own end speeds only). Invalid options, game or end speeds throw
// std::invalid_argument.
VvPartitionResult ComputeVvPartition(const VvGame& game, const VvPartitionOptions& options = {},
                                     const RunContext& run = {}, const VvDispersalResult* dispersal = nullptr,
                                     const EndPointSet* band_end_points = nullptr);

}  // namespace pkbarrier

#endif  // PKBARRIER_VV_PARTITION_H_
