// The dispersal point followed in ε, the strength of thrust and drag (vv/continuation.h;
// docs/VARIABLE_VELOCITY.md §5c): ε = 0 is chapter V's x_DS, the branch of ν-family roots
// that starts near it is followed correctly (each step equals an independent ν search at
// that ε), and the chapter VI root (ε = 1) lies on another branch.
#include "pkbarrier/vv/continuation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "pkbarrier/vv/dispersal.h"

namespace pkbarrier {
namespace {

// Chapter V's x_DS (docs/VARIABLE_VELOCITY.md §5, the CV dispersal tests): −2323.256 ft,
// quoted to 0.01 ft; the issue pins it to 0.1 ft.
constexpr double kChapterFiveXdsFt = -2323.26;
constexpr double kChapterFiveToleranceFt = 0.1;
// Two Brent refinements of one root to 1e-12 in ν: p moves ~2,500 ft per unit ν there,
// so 1e-9 ft apart; 1e-3 ft leaves room for the different brackets' last iterates.
constexpr double kSameRootToleranceFt = 1e-3;

// The ν search around the ch. V-like root (ν ∈ [−0.2, 0], 81 samples): at ε = 0.1 it
// finds that root alone, the start of the branch (docs/VARIABLE_VELOCITY.md §5c).
VvDispersalOptions NarrowSearch() {
  VvDispersalOptions search;
  search.nu_min = -0.2;
  search.nu_max = 0.0;
  search.nu_samples = 81;
  return search;
}

TEST(VvContinuation, ScalingLeavesTheTurnLimitAndScalesThrustAndDrag) {
  const VvGame game = ChapterSixGame();
  const VvGame half = ScaleSpeedDynamics(game, 0.5);
  for (double v : {400.0, 850.0}) {
    EXPECT_DOUBLE_EQ(half.pursuer.Thrust(v), 0.5 * game.pursuer.Thrust(v));
    EXPECT_NEAR(half.pursuer.Drag(v, 2.0), 0.5 * game.pursuer.Drag(v, 2.0), 1e-12 * game.pursuer.Drag(v, 2.0));
    EXPECT_EQ(half.pursuer.MaxTurnControl(v), game.pursuer.MaxTurnControl(v));
  }
  EXPECT_FALSE(ScaleSpeedDynamics(game, 0.0).pursuer.HasSpeedDynamics());
  EXPECT_THROW(ScaleSpeedDynamics(game, -0.1), std::invalid_argument);
  EXPECT_THROW(ScaleSpeedDynamics(game, std::nan("")), std::invalid_argument);
}

TEST(VvContinuation, AtEpsilonZeroTheDispersalPointIsChapterFives) {
  const VvDispersalResult r = FindVvDispersalPoint(ScaleSpeedDynamics(ChapterSixGame(), 0.0));
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.method, VvDispersalMethod::kSingularArc);
  EXPECT_NEAR(r.p_ft, kChapterFiveXdsFt, kChapterFiveToleranceFt);
}

// Each root the continuation reaches is the root an independent ν search finds at that ε
// (its own sampling, its own brackets), and the branch starting near chapter V's point
// tends to it: p decreases towards −2323 as ε falls.
TEST(VvContinuation, EveryStepIsTheRootAnIndependentSearchFinds) {
  const VvGame game = ChapterSixGame();
  const VvDispersalOptions search = NarrowSearch();
  const VvDispersalResult start = FindVvDispersalPoint(ScaleSpeedDynamics(game, 0.1), search);
  ASSERT_EQ(start.status, Status::kOk) << start.message;
  const VvDispersalBranch branch = FollowVvDispersalRoot(game, 0.1, 0.05, start.nu, start.t0_s);
  ASSERT_TRUE(branch.reached_end) << branch.lost_reason;
  ASSERT_GE(branch.points.size(), 3u);
  EXPECT_NEAR(branch.points.front().p_ft, start.p_ft, kSameRootToleranceFt);
  const VvBranchPoint& end = branch.points.back();
  EXPECT_DOUBLE_EQ(end.epsilon, 0.05);
  const VvDispersalResult independent = FindVvDispersalPoint(ScaleSpeedDynamics(game, 0.05), search);
  ASSERT_EQ(independent.status, Status::kOk) << independent.message;
  EXPECT_NEAR(end.p_ft, independent.p_ft, kSameRootToleranceFt);
  EXPECT_NEAR(end.nu, independent.nu, 1e-9);
  EXPECT_NEAR(end.t0_s, independent.t0_s, 1e-6);
  for (std::size_t i = 1; i < branch.points.size(); ++i) {
    EXPECT_LT(branch.points[i].p_ft, branch.points[i - 1].p_ft);
    EXPECT_GT(branch.points[i].p_ft, kChapterFiveXdsFt);
    EXPECT_LT(std::abs(branch.points[i].residual_rad), 1e-6);
  }
}

// The chapter VI root does not continue the chapter V point: followed down from ε = 1 it
// stays far ahead of E (p > 10,000 ft) and its crossing disappears before ε = 0.74, while
// the branch from chapter V followed up stays behind E and ends before ε = 0.76: the ε
// ranges of the two branches do not meet.
TEST(VvContinuation, TheChapterSixRootLiesOnAnotherBranch) {
  const VvGame game = ChapterSixGame();
  const VvDispersalResult six = FindVvDispersalPoint(game);
  ASSERT_EQ(six.status, Status::kOk) << six.message;
  const VvDispersalBranch down = FollowVvDispersalRoot(game, 1.0, 0.0, six.nu, six.t0_s);
  EXPECT_FALSE(down.reached_end);
  EXPECT_GT(down.lost_at_epsilon, 0.74) << down.lost_reason;
  EXPECT_LT(down.lost_at_epsilon, 0.80) << down.lost_reason;
  for (const VvBranchPoint& p : down.points) EXPECT_GT(p.p_ft, 10000.0) << p.epsilon;
  const VvDispersalOptions search = NarrowSearch();
  const VvDispersalResult start = FindVvDispersalPoint(ScaleSpeedDynamics(game, 0.1), search);
  ASSERT_EQ(start.status, Status::kOk) << start.message;
  const VvDispersalBranch up = FollowVvDispersalRoot(game, 0.1, 1.0, start.nu, start.t0_s);
  EXPECT_FALSE(up.reached_end);
  for (const VvBranchPoint& p : up.points) EXPECT_LT(p.p_ft, 0.0) << p.epsilon;
  EXPECT_LT(up.points.back().epsilon, down.points.back().epsilon);
  EXPECT_LT(up.lost_at_epsilon, down.points.back().epsilon) << up.lost_reason;
}

}  // namespace
}  // namespace pkbarrier
