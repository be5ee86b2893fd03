// Reading the capture region (capture_region.h): the p-axis interval, heading band, slices
// and projection on value functions with known answers, and the solve on air3D.
#include <cmath>

#include <gtest/gtest.h>

#include "pkbarrier/capture/capture_region.h"
#include "air3d_fixture.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A region whose V is given in closed form, on the default-shaped grid.
CaptureRegion Synthetic(const CaptureGridSpec& spec, double (*v)(double, double, double)) {
  CaptureRegion r;
  r.grid = spec.MakeGrid();
  r.values = r.grid.Sample([v](const levelset::Grid::Point& x) { return v(x[0], x[1], x[2]); });
  return r;
}

// Captured for X ∈ [−7300, −3000] (p ∈ [−2300, 2000]) with |ψ| ≤ 0.1 + 1e-4·(X + 7300)
// (the band widens towards the front); linear in X and ψ, so the interpolated edges are exact.
double Wedge(double x, double y, double psi) {
  const double along = std::max(-7300.0 - x, x + 3000.0);
  const double heading = std::abs(psi) - (0.1 + 1e-5 * (x + 7300.0));
  return std::max({along, 1000.0 * heading, std::abs(y) - 2000.0});
}

TEST(CaptureRegionTest, PAxisIntervalAndHeadingBandOfAKnownWedge) {
  CaptureGridSpec spec;  // X [−9000, −1000] × 41 (200 ft), Y ±6000 × 61, ψ 360 periodic
  const CaptureRegion r = Synthetic(spec, Wedge);
  const PAxisCapture axis = PAxisInterval(r);
  ASSERT_TRUE(axis.found);
  // Linear V between nodes: the interpolated ends are exact to rounding.
  EXPECT_CLOSE(axis.rear_p_ft, -2300.0, 1e-6);
  EXPECT_CLOSE(axis.front_p_ft, 2000.0, 1e-6);
  EXPECT_FALSE(axis.rear_at_grid_edge);
  EXPECT_FALSE(axis.front_at_grid_edge);
  // One band row per captured X node: −7200 … −3000 (22 nodes).
  ASSERT_EQ(axis.heading_band.size(), 22u);
  for (const HeadingBandSample& s : axis.heading_band) {
    const double x = s.p_ft - 5000.0;
    // Where the along-axis term is within a ψ cell's worth (1000·1° ≈ 17) of dominating, V is
    // not linear in ψ between the nodes next to the band's edge; check the interior rows.
    if (std::max(-7300.0 - x, x + 3000.0) > -50.0) continue;
    const double half_width = 0.1 + 1e-5 * (s.p_ft - 5000.0 + 7300.0);
    // ψ spacing is 1°; V is linear in |ψ| between nodes, so the band edge is exact.
    EXPECT_CLOSE(s.heading_max_rad, half_width, 1e-9) << s.p_ft;
    EXPECT_CLOSE(s.heading_min_rad, -half_width, 1e-9) << s.p_ft;
  }
}

// The faces the capture set reaches: a captured node on index 0 or nodes − 1 of an axis
// that is not periodic; none for a periodic axis, none for a set inside the box.
TEST(CaptureRegionTest, TheFacesTheCaptureSetReaches) {
  const levelset::Grid grid({levelset::GridAxis{0.0, 4.0, 5}, levelset::GridAxis{0.0, 3.0, 4},
                             levelset::GridAxis{-3.14159265358979323846, 3.14159265358979323846, 6,
                                                levelset::BoundaryKind::kPeriodic}});
  std::vector<double> values(grid.size(), 1.0);
  EXPECT_TRUE(CaptureSetAtGridEdges(grid, values).empty());
  values[grid.FlatIndex({2, 1, 0})] = -1.0;  // inside (X, Y); ψ index 0, but ψ is periodic
  EXPECT_TRUE(CaptureSetAtGridEdges(grid, values).empty());
  values[grid.FlatIndex({4, 0, 3})] = 0.0;  // on the X upper and the Y lower face (V = 0 counts)
  const std::vector<GridEdgeReach> edges = CaptureSetAtGridEdges(grid, values);
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].axis, 0);
  EXPECT_TRUE(edges[0].upper);
  EXPECT_EQ(edges[1].axis, 1);
  EXPECT_FALSE(edges[1].upper);
  EXPECT_THROW(CaptureSetAtGridEdges(grid, std::vector<double>(3, 0.0)), std::invalid_argument);
}

TEST(CaptureRegionTest, SlicesAndProjection) {
  CaptureGridSpec spec;
  spec.psi_periodic = false;  // the extrapolated ψ range [−π/2, π/2]
  spec.psi_nodes = 181;
  const CaptureRegion r = Synthetic(spec, Wedge);
  const Slice2d q0 = QZeroSlice(r);
  ASSERT_EQ(q0.columns.size(), 41u);
  ASSERT_EQ(q0.rows.size(), 181u);
  ASSERT_EQ(q0.value.size(), 41u * 181u);
  EXPECT_CLOSE(q0.columns.front(), -9000.0 + 5000.0, 1e-9);  // p = X + offset
  EXPECT_CLOSE(q0.rows.front(), -kPi / 2.0, 1e-12);
  const std::size_t row_psi0 = 90, col_p0 = 25;  // ψ = 0, X = −4000
  EXPECT_CLOSE(q0.value[row_psi0 * 41 + col_p0], Wedge(-4000.0, 0.0, 0.0), 1e-9);
  const Slice2d at = PsiSlice(r, 0.05);
  ASSERT_EQ(at.rows.size(), 61u);
  EXPECT_CLOSE(at.value[30 * 41 + 25], Wedge(-4000.0, 0.0, 0.05), 1e-6);
  const Slice2d projection = Projection(r);
  // min over ψ: at ψ = 0 the heading term is most negative.
  EXPECT_CLOSE(projection.value[30 * 41 + 25], Wedge(-4000.0, 0.0, 0.0), 1e-9);
  EXPECT_GT(projection.value[30 * 41 + 5], 0.0);  // X = −8000: behind the interval
  EXPECT_CLOSE(r.CaptureVolume(), static_cast<double>(levelset::CountNonPositive(r.values)) * r.grid.CellVolume(), 0.0);
}

TEST(CaptureRegionTest, NoCaptureOnTheAxisAndNearBoundary) {
  CaptureGridSpec spec;
  const CaptureRegion none = Synthetic(spec, [](double, double, double) { return 1.0; });
  EXPECT_FALSE(PAxisInterval(none).found);
  const CaptureRegion r = Synthetic(spec, Wedge);
  EXPECT_TRUE(r.NearBoundary(-7300.0, 0.0, 0.0, 2));   // on the rear edge
  EXPECT_FALSE(r.NearBoundary(-5000.0, 0.0, 0.0, 2));  // deep inside: 0.1 rad ≥ 5 ψ cells
  EXPECT_FALSE(r.NearBoundary(-5000.0, 0.0, 1.0, 2));  // far outside in ψ
  EXPECT_TRUE(r.InGrid(-5000.0, 0.0, 3.0));
  EXPECT_FALSE(r.InGrid(-500.0, 0.0, 0.0));
}

TEST(CaptureRegionTest, Air3dSolveIsSymmetricAndConverges) {
  // The game of two identical cars (circle R = 5): the region is mirror-symmetric,
  // V(X, Y, ψ) = V(X, −Y, −ψ), and stops growing (Merz: by t ≈ 2.8).
  levelset::CvGameParameters game;  // speeds 5, turn rates 1
  const CaptureTarget target = Air3dTarget();
  const CaptureGridSpec spec = Air3dGrid(27, 21, 24);
  levelset::LevelSetOptions solver = Air3dSolver(6.0);
  solver.convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  solver.convergence_window = 0.5;
  const CaptureRegion r = ComputeCaptureRegion(game, target, spec, solver, RunContext{});
  ASSERT_EQ(r.summary.status, Status::kOk) << r.summary.message;
  EXPECT_TRUE(r.summary.converged);
  EXPECT_LT(r.summary.converged_at, 4.0);
  double worst = 0.0;
  for (int i = 0; i < 27; ++i) {
    for (int j = 0; j < 21; ++j) {
      for (int k = 1; k < 24; ++k) {
        const double a = r.values[r.grid.FlatIndex({i, j, k})];
        const double b = r.values[r.grid.FlatIndex({i, 20 - j, 24 - k})];
        worst = std::max(worst, std::abs(a - b));
      }
    }
  }
  // The scheme is symmetric up to the order of floating-point sums.
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(r.CaptureVolume(), 0.0);
  std::string error;
  CaptureGridSpec bad = spec;
  bad.x_nodes = 3;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_THROW(ComputeCaptureRegion(game, target, bad, solver, RunContext{}), std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier::capture
