// air3D ("game of two identical cars") against Merz's analytic barrier (issue 4's headline
// oracle; tests/data/merz/README.md). Coordinates as in the README / ToolboxLS air3D.m:
// x ∈ [−6, 20], y ∈ [−10, 10], ψ ∈ [0, 2π) periodic, v_a = v_b = 5, |a|, |b| ≤ 1, capture
// radius 5. The CSV holds barrier points for ψ ∈ [π, 2π]; the other half follows by the
// symmetry (x, y, ψ) → (x, −y, 2π − ψ). The computed V should vanish at every barrier point.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "pkbarrier/levelset/level_set_solver.h"
#include "test_util.h"

namespace pkbarrier::levelset {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Issue 4's acceptance at 51×40×50 with WENO5 + RK3: |V| at the barrier points, points with
// ψ within π/20 of 0 (mod 2π) excluded, where grids overestimate the collapsing slice.
constexpr double kMerzRmsTolerance = 0.06;
constexpr double kMerzMaxTolerance = 0.5;
constexpr double kExcludedPsi = kPi / 20.0;

struct BarrierPoint {
  double x, y, psi;
};

std::vector<BarrierPoint> LoadMerzPoints() {
  const std::string path = std::string(PKB_TEST_DATA_DIR) + "/merz/merz_barrier_points_psi_pi_to_2pi.csv";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<BarrierPoint> points;
  std::string line;
  std::getline(in, line);  // header x,y,psi
  while (std::getline(in, line)) {
    BarrierPoint p{};
    char c1 = 0, c2 = 0;
    std::istringstream row(line);
    if (row >> p.x >> c1 >> p.y >> c2 >> p.psi) points.push_back(p);
  }
  return points;
}

// Distance of ψ from 0 modulo 2π.
double AngleFromZero(double psi) {
  const double r = std::fmod(std::abs(psi), 2.0 * kPi);
  return std::min(r, 2.0 * kPi - r);
}

struct MerzErrors {
  double rms = 0.0, max = 0.0;
  std::size_t points = 0;
};

MerzErrors Compare(const Grid& grid, const std::vector<double>& v, const std::vector<BarrierPoint>& points) {
  MerzErrors e;
  double sum = 0.0;
  for (const BarrierPoint& p : points) {
    for (int mirror = 0; mirror < 2; ++mirror) {
      const double y = mirror ? -p.y : p.y, psi = mirror ? 2.0 * kPi - p.psi : p.psi;
      if (AngleFromZero(psi) <= kExcludedPsi + 1e-9) continue;
      const double value = grid.Interpolate(v, {p.x, y, psi}, OffGrid::kNaN);
      EXPECT_TRUE(std::isfinite(value)) << p.x << " " << y << " " << psi;
      sum += value * value;
      e.max = std::max(e.max, std::abs(value));
      ++e.points;
    }
  }
  e.rms = std::sqrt(sum / static_cast<double>(e.points));
  return e;
}

Grid Air3dGrid(int nx, int ny, int npsi) {
  return Grid({{-6.0, 20.0, nx, BoundaryKind::kExtrapolate},
               {-10.0, 10.0, ny, BoundaryKind::kExtrapolate},
               {0.0, 2.0 * kPi, npsi, BoundaryKind::kPeriodic}});
}

void RunMerz(int nx, int ny, int npsi, Dissipation dissipation, bool check) {
  const std::vector<BarrierPoint> points = LoadMerzPoints();
  ASSERT_EQ(points.size(), 2612u);
  const Grid grid = Air3dGrid(nx, ny, npsi);
  const CvGameHamiltonian h = CvGameHamiltonian::FromAir3d(Air3dParameters{});
  std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::hypot(x[0], x[1]) - 5.0; });
  LevelSetOptions o;
  o.spatial = SpatialScheme::kWeno5;
  o.time = TimeScheme::kRk3;
  o.dissipation = dissipation;
  o.horizon = 2.8;
  const auto start = std::chrono::steady_clock::now();
  const LevelSetSummary s = SolveReachableTube(grid, h, o, RunContext{}, &v);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  const MerzErrors e = Compare(grid, v, points);
  const std::size_t captured = CountNonPositive(v);
  std::printf("air3D %dx%dx%d WENO5+RK3 %s LF to t=2.8: %ld steps, %.2f s (%.3g node-updates/s), "
              "Merz |V| rms %.4f max %.4f over %zu points, capture nodes %zu (volume %.3f)\n",
              nx, ny, npsi, DissipationToString(dissipation), s.steps, seconds,
              3.0 * static_cast<double>(s.steps) * static_cast<double>(grid.size()) / seconds, e.rms, e.max,
              e.points, captured, static_cast<double>(captured) * grid.CellVolume());
  // The ψ = π slice reaches x = 17.8204 on y = 0 (README): the crossing of V along x there.
  double tip = std::nan("");
  for (double x = 10.0; x < 20.0; x += 0.001) {
    if (grid.Interpolate(v, {x, 0.0, kPi}) > 0.0) {
      tip = x;
      break;
    }
  }
  std::printf("  psi = pi tip on y = 0: x = %.4f (Merz 17.8204)\n", tip);
  // Continue to t = 3.2: the capture set must not grow (infinite-horizon set reached by 2.8).
  o.horizon = 0.4;
  const LevelSetSummary s2 = SolveReachableTube(grid, h, o, RunContext{}, &v);
  ASSERT_EQ(s2.status, Status::kOk) << s2.message;
  const std::size_t captured_later = CountNonPositive(v);
  std::printf("  capture nodes at t = 3.2: %zu (growth %zd)\n", captured_later,
              static_cast<std::ptrdiff_t>(captured_later) - static_cast<std::ptrdiff_t>(captured));
  if (!check) return;
  EXPECT_LE(e.rms, kMerzRmsTolerance);
  EXPECT_LE(e.max, kMerzMaxTolerance);
  EXPECT_EQ(captured_later, captured);
  EXPECT_CLOSE(tip, 17.8204, grid.spacing(0));  // within one x cell
}

TEST(MerzAir3dTest, GlobalLaxFriedrichs51x40x50) { RunMerz(51, 40, 50, Dissipation::kGlobal, true); }

TEST(MerzAir3dTest, LocalLaxFriedrichs51x40x50) { RunMerz(51, 40, 50, Dissipation::kLocal, true); }

// 101×78×100 takes longer than a unit test should: run with PKB_MERZ_FINE=1 to measure.
TEST(MerzAir3dTest, Fine101x78x100) {
  if (std::getenv("PKB_MERZ_FINE") == nullptr) GTEST_SKIP() << "set PKB_MERZ_FINE=1 to run";
  RunMerz(101, 78, 100, Dissipation::kGlobal, false);
}

}  // namespace
}  // namespace pkbarrier::levelset
