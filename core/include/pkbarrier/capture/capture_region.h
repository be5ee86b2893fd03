// The capture region of the constant-velocity game by the level-set method, and what is
// read off it (issue 4; SPEC §6): the p-axis capture interval and its heading band (the
// level-set analogue of the thesis's Fig 9), planar slices, the p–q projection (Fig 10)
// and the capture volume.
//
// The grid is (X, Y, ψ) in E-body coordinates (capture_target.h), row-major with ψ varying
// fastest (levelset/grid.h): value index = (i_X·n_Y + i_Y)·n_ψ + i_ψ. ψ is periodic on
// [−π, π) by default; a narrower extrapolated ψ range may be asked for when the region is
// known to lie inside it (the chapter V case lies within |ψ| ≤ 90°), and then its edges must
// be shown not to change the answer (docs/LEVELSET.md). X and Y edges are extrapolated.
// V(x) ≤ 0 means P can force the state into the terminal set (the value's sign convention,
// levelset/level_set_solver.h).
//
// Units: ft, rad, s. Thread-safety: ComputeCaptureRegion is reentrant; results are plain
// values, const access is safe from any thread.
#ifndef PKBARRIER_CAPTURE_CAPTURE_REGION_H_
#define PKBARRIER_CAPTURE_CAPTURE_REGION_H_

#include <string>
#include <vector>

#include "pkbarrier/capture/capture_target.h"
#include "pkbarrier/game.h"
#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "pkbarrier/levelset/grid.h"
#include "pkbarrier/levelset/level_set_solver.h"
#include "pkbarrier/run_context.h"

namespace pkbarrier::capture {

// The level-set form of a CV game: its speeds and maximum turn rates ω = g·u_max/V.
levelset::CvGameParameters LevelSetGame(const CvGame& game);

struct CaptureGridSpec {
  double x_min_ft = -9000.0, x_max_ft = -1000.0;  // X range (both ends are nodes)
  int x_nodes = 41;
  double y_min_ft = -6000.0, y_max_ft = 6000.0;
  int y_nodes = 61;
  int psi_nodes = 360;       // over the ψ range
  bool psi_periodic = true;  // [−π, π) periodic; otherwise [psi_min_rad, psi_max_rad], both nodes
  double psi_min_rad = -1.57079632679489661923, psi_max_rad = 1.57079632679489661923;

  bool IsValid(std::string* error) const;
  levelset::Grid MakeGrid() const;
};

// The solver's output on its grid, with the game and target it was computed for.
struct CaptureRegion {
  levelset::CvGameParameters game;
  CaptureTarget target;
  levelset::Grid grid{{levelset::GridAxis{}}};
  std::vector<double> values;  // V at the nodes (ft, the unit of l)
  levelset::LevelSetSummary summary;

  // V interpolated at (X, Y, ψ); ψ modulo 2π on a periodic axis, clamped to the grid box
  // otherwise (outside the box the region is not known: callers check InGrid).
  double ValueAt(double x_ft, double y_ft, double psi_rad) const;
  bool InGrid(double x_ft, double y_ft, double psi_rad) const;
  // ∇V by central differences of the interpolant with one grid spacing per dimension.
  void GradientAt(double x_ft, double y_ft, double psi_rad, double gradient[3]) const;
  // Nodes with V ≤ 0 times the cell volume, ft²·rad.
  double CaptureVolume() const;
  // True if a node of the other sign lies within `cells` grid cells (per dimension) of the
  // state's nearest node: the state is too close to the computed boundary to classify.
  bool NearBoundary(double x_ft, double y_ft, double psi_rad, int cells) const;
};

// True if a node within `cells` nodes (per dimension, wrapping on periodic axes) of the node
// nearest to x (grid coordinates, angles already wrapped to (−π, π]) has V ≤ 0 different from `inside`: the shared test behind
// CaptureRegion::NearBoundary and VvCaptureRegion::NearBoundary.
bool OtherSignNear(const levelset::Grid& grid, const std::vector<double>& values, const levelset::Grid::Point& x,
                   bool inside, int cells);
// ∇V at x (grid coordinates) by central differences of the multilinear interpolant, one grid
// spacing per dimension, off-grid points clamped; gradient[d] for every axis d, in the grid's
// order. The shared rule behind CaptureRegion::GradientAt and VvCaptureRegion::GradientAt.
void CentralDifferenceGradient(const levelset::Grid& grid, const std::vector<double>& values,
                               const levelset::Grid::Point& x, double* gradient);
// True if the angle (any real, taken modulo 2π) lies on the axis: always for a periodic
// axis, within [min, max] after wrapping to (−π, π] otherwise.
bool HeadingOnAxis(const levelset::GridAxis& axis, double psi_rad);

// Samples l on the grid and evolves V_τ = min(0, H) (level_set_solver.h) to
// solver.horizon or convergence. Throws std::invalid_argument for an invalid spec,
// target or solver options (callers validate first).
CaptureRegion ComputeCaptureRegion(const levelset::CvGameParameters& game, const CaptureTarget& target,
                                   const CaptureGridSpec& grid, const levelset::LevelSetOptions& solver,
                                   const RunContext& context);

// One row of the heading band: at p on the p axis (q = 0), the headings ψ ∈
// [heading_min, heading_max] (the run of V ≤ 0 through ψ = 0) are captured.
// A face of the grid's box that the capture set {V ≤ 0} reaches: a node on it (index 0 of
// `axis` for the lower face, nodes − 1 for the upper) has V ≤ 0. There the set's extent is
// the grid's, not the game's: the set may go on beyond the face (issue 14: a narrowed ψ range
// or X/Y window is sound only while no face is reached). Periodic axes have no faces.
struct GridEdgeReach {
  int axis = 0;
  bool upper = false;
};
// Every face reached, by axis then lower before upper. Any dimension (the 3-D regions and
// the 5-D values alike); `values` has grid.size() entries.
std::vector<GridEdgeReach> CaptureSetAtGridEdges(const levelset::Grid& grid, const std::vector<double>& values);

struct HeadingBandSample {
  double p_ft = 0.0;
  double heading_min_rad = 0.0, heading_max_rad = 0.0;
};

// The capture interval on the p axis at ψ = 0 (q = 0): the run of V(X, 0, 0) ≤ 0 that
// contains the target's own stretch of the axis (or, if that is not captured, the longest
// run), its ends found by linear interpolation between nodes. found = false when no node
// of the axis is captured.
struct PAxisCapture {
  bool found = false;
  double rear_p_ft = 0.0, front_p_ft = 0.0;
  bool rear_at_grid_edge = false, front_at_grid_edge = false;  // the run reaches the grid's X edge
  std::vector<HeadingBandSample> heading_band;                 // one per X node inside the run
};
PAxisCapture PAxisInterval(const CaptureRegion& region);

// A planar table of V: rows × columns, row-major (value[r·columns.size() + c]).
struct Slice2d {
  std::vector<double> columns;  // p (ft)
  std::vector<double> rows;     // ψ (rad) for the q = 0 slice, q (ft) otherwise
  std::vector<double> value;
};
// V on the q = 0 plane: rows ψ nodes, columns p at the X nodes (interpolated in Y).
Slice2d QZeroSlice(const CaptureRegion& region);
// V on the plane ψ = psi (interpolated in ψ): rows q at the Y nodes, columns p.
Slice2d PsiSlice(const CaptureRegion& region, double psi_rad);
// min over the ψ nodes of V: ≤ 0 where some heading captures (the p–q projection).
Slice2d Projection(const CaptureRegion& region);

}  // namespace pkbarrier::capture

#endif  // PKBARRIER_CAPTURE_CAPTURE_REGION_H_
