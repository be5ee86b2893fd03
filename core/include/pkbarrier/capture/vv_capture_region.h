// The capture region of the variable-velocity game by the level-set method in 5-D (SPEC §6;
// levelset/vv_game_hamiltonian.h; docs/LEVELSET.md "The variable-velocity game in 5-D").
//
// The grid is (V_p, V_e, X, Y, ψ), row-major with ψ fastest: each (V_p, V_e) node pair owns a
// contiguous block laid out exactly as capture_region.h's CV grid (X, Y, ψ):
//   value index = ((i_Vp·n_Ve + i_Ve)·n_X + i_X)·n_Y + i_Y)·n_ψ + i_ψ.
// The target function l does not depend on the speeds (the terminal set is geometric): the
// CV target is sampled on every speed block. The speed box is the model's validity domain
// (by default MinSpeed … the Mach-limit speed of each aircraft); its edges are extrapolated
// (outflow), so values near a speed edge carry that boundary's error (docs/LEVELSET.md).
//
// Units: ft, ft/s, rad, s. Thread-safety: ComputeVvCaptureRegion is reentrant; results are
// plain values, const access is safe from any thread.
#ifndef PKBARRIER_CAPTURE_VV_CAPTURE_REGION_H_
#define PKBARRIER_CAPTURE_VV_CAPTURE_REGION_H_

#include <string>
#include <vector>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/capture_target.h"
#include "pkbarrier/levelset/grid.h"
#include "pkbarrier/levelset/level_set_solver.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/vv/game.h"

namespace pkbarrier::capture {

struct VvCaptureGridSpec {
  // X, Y, ψ as in the CV game. The default is a 5-D budget: X [−9000, −1000] × 21, Y ±6000 × 31
  // (400 ft), ψ [−90°, 90°] × 55 (3.33°, extrapolated); with 5 × 5 speeds 895,125 nodes: the
  // cheapest grid of the convergence study whose τ = 30 s rear bound lies within its stated
  // uncertainty of the limit (docs/VV_CONVERGENCE.md §3; wall time in bench/RESULTS.md).
  CaptureGridSpec position_heading = DefaultPositionHeading();
  // Speed ranges, ft/s; 0 = the aircraft's MinSpeed() (min) / its Mach-limit speed (max).
  double pursuer_speed_min_ft_s = 0.0, pursuer_speed_max_ft_s = 0.0;
  int pursuer_speed_nodes = 5;  // ≥ 5; 145 ft/s on the F-4E box
  double evader_speed_min_ft_s = 0.0, evader_speed_max_ft_s = 0.0;
  int evader_speed_nodes = 5;

  static CaptureGridSpec DefaultPositionHeading();
  // Names the field, its value and the rule (the speed ranges are checked against the game
  // in MakeGrid / ComputeVvCaptureRegion).
  bool IsValid(std::string* error) const;
  // The speed range of a player with the 0 defaults resolved, ft/s.
  void PursuerSpeedRange(const VvGame& game, double* min_ft_s, double* max_ft_s) const;
  void EvaderSpeedRange(const VvGame& game, double* min_ft_s, double* max_ft_s) const;
  // Throws std::invalid_argument for an invalid spec or a speed range outside (0, ∞) or empty.
  levelset::Grid MakeGrid(const VvGame& game) const;
};

// The solver's output on its grid, with the game and target it was computed for.
struct VvCaptureRegion {
  VvCaptureRegion(const VvGame& game_in, const CaptureTarget& target_in, const levelset::Grid& grid_in)
      : game(game_in), target(target_in), grid(grid_in) {}

  VvGame game;
  CaptureTarget target;
  levelset::Grid grid;
  std::vector<double> values;  // V at the nodes (ft, the unit of l)
  levelset::LevelSetSummary summary;

  // V interpolated (multilinear) at the state; clamped to the grid box (callers check InGrid).
  double ValueAt(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s) const;
  bool InGrid(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s) const;
  // ∇V by central differences of the interpolant with one grid spacing per dimension
  // (CentralDifferenceGradient), in the grid's order (V_p, V_e, X, Y, ψ): the gradient
  // argument of levelset::VvGameHamiltonian.
  void GradientAt(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s,
                  double gradient[5]) const;
  // The 3-D (X, Y, ψ) region at fixed start speeds (linear in the speeds between nodes; the
  // exact block at node speeds), as a CaptureRegion whose game holds those speeds and the
  // u_max-derived maximum turn rates ω = g u_max(V)/V.
  CaptureRegion SliceAtSpeeds(double vp_ft_s, double ve_ft_s) const;
  // Nodes with V ≤ 0 times the cell volume, ft²·rad·(ft/s)².
  double CaptureVolume() const;
  // As CaptureRegion::NearBoundary, over all five dimensions.
  bool NearBoundary(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s, int cells) const;
};

// Samples l on the grid and evolves V_τ = min(0, H) to solver.horizon or convergence.
// Throws std::invalid_argument for an invalid game, spec, target or solver options.
VvCaptureRegion ComputeVvCaptureRegion(const VvGame& game, const CaptureTarget& target,
                                       const VvCaptureGridSpec& grid, const levelset::LevelSetOptions& solver,
                                       const RunContext& context);

}  // namespace pkbarrier::capture

#endif  // PKBARRIER_CAPTURE_VV_CAPTURE_REGION_H_
