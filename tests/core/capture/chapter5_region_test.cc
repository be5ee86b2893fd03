// The chapter V capture region against the thesis's partition and against engagements
// (issue 4's cross-check and validation, in small; docs/LEVELSET.md has the full study).
// About 12 s of solver time on two cores in Release; skipped under the sanitizers, where
// it would take minutes (the same code paths run there on air3D).
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/game.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;
// x_DS of the backward-integration partition (Table I case; DispersalTest).
constexpr double kXdsFt = -2323.256;
// The level set's rear bound at 200 ft / 1° cells with δ = 2°: within a quarter cell of x_DS
// (the study's spread over grids, δ and angle scales was 1–24 ft behind it).
constexpr double kRearToleranceFt = 50.0;


TEST(ChapterFiveRegionTest, RearBoundIsXdsAndEngagementsAgree) {
  if (testing::kSanitized) GTEST_SKIP() << "minutes under ASan; the air3D tests cover the same code";
  const CvGame cv = ChapterFiveGame();
  const levelset::CvGameParameters game = LevelSetGame(cv);
  CaptureTarget target;
  target.contour = cv.target;
  target.boresight_tolerance_rad = 2.0 * kPi / 180.0;
  CaptureGridSpec grid;  // X [−9000, −1000] × 41, Y ±6000 × 61
  grid.psi_periodic = false;
  grid.psi_nodes = 181;  // ψ ∈ [−90°, 90°]: the region lies well inside (docs/LEVELSET.md)
  levelset::LevelSetOptions solver;
  solver.horizon = 40.0;
  solver.convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  solver.convergence_window = 2.0;
  const CaptureRegion region = ComputeCaptureRegion(game, target, grid, solver, RunContext{});
  ASSERT_EQ(region.summary.status, Status::kOk) << region.summary.message;
  ASSERT_TRUE(region.summary.converged);
  const PAxisCapture axis = PAxisInterval(region);
  ASSERT_TRUE(axis.found);
  EXPECT_CLOSE(axis.rear_p_ft, kXdsFt, kRearToleranceFt);
  EXPECT_CLOSE(axis.front_p_ft, cv.target.semi_minor_ft, 0.5 * region.grid.spacing(0));  // x_PB = +a

  // Five states inside and five outside, away from the boundary: each side's optimal
  // feedback wins against every strategy of the other.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ux(-8800, -1200), uy(-5800, 5800), upsi(-85 * kPi / 180, 85 * kPi / 180);
  EngagementOptions options;
  options.sample_spacing_s = options.horizon_s;
  int inside = 0, outside = 0;
  while (inside < 5 || outside < 5) {
    const EBodyState s{ux(rng), uy(rng), upsi(rng)};
    if (region.NearBoundary(s.x_ft, s.y_ft, s.psi_rad, 2)) continue;
    const bool captured_set = region.ValueAt(s.x_ft, s.y_ft, s.psi_rad) <= 0.0;
    if (captured_set ? inside >= 5 : outside >= 5) continue;
    ++(captured_set ? inside : outside);
    for (Strategy other : kAllStrategies) {
      options.pursuer = captured_set ? Strategy::kOptimal : other;
      options.evader = captured_set ? other : Strategy::kOptimal;
      const EngagementResult r = SimulateEngagement(game, target, &region, s, options, RunContext{});
      EXPECT_EQ(r.captured, captured_set) << "(" << s.x_ft << ", " << s.y_ft << ", " << s.psi_rad << ") P "
                                          << StrategyToString(options.pursuer) << " E "
                                          << StrategyToString(options.evader) << ": " << r.message;
    }
  }
}

}  // namespace
}  // namespace pkbarrier::capture
