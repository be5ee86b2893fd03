// The 5-D variable-velocity capture region (capture/vv_capture_region.h) on tiny grids: the
// reduction to the CV game when V̇ ≡ 0 (bit for bit), the mirror symmetry, SliceAtSpeeds,
// argument checks, and (Release only) the chapter VI region against the CV region at its
// end speeds with forward engagement checks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "../vv_test_util.h"
#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/vv/game.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;


CaptureTarget TargetOf(const VvGame& game) {
  CaptureTarget target;
  target.contour = game.target;
  return target;
}

// A tiny grid: X [−9000, −1000] × 17, Y ±6000 × 17, ψ ±90° × 19, speeds × 5 on `speeds`.
VvCaptureGridSpec TinySpec(double v_lo, double v_hi) {
  VvCaptureGridSpec spec;
  spec.position_heading.x_nodes = 17;
  spec.position_heading.y_nodes = 17;
  spec.position_heading.psi_periodic = false;
  spec.position_heading.psi_nodes = 19;
  spec.pursuer_speed_min_ft_s = spec.evader_speed_min_ft_s = v_lo;
  spec.pursuer_speed_max_ft_s = spec.evader_speed_max_ft_s = v_hi;
  spec.pursuer_speed_nodes = spec.evader_speed_nodes = 5;
  return spec;
}

// The CV game of a VV game at fixed speeds (its u_max at those speeds).
levelset::CvGameParameters CvAt(const VvGame& game, double vp, double ve) {
  CvGame cv = TerminalCvGame(game);
  cv.pursuer_speed_ft_s = vp;
  cv.evader_speed_ft_s = ve;
  cv.pursuer_u_max = game.pursuer.MaxTurnControl(vp);
  cv.evader_u_max = game.evader.MaxTurnControl(ve);
  return LevelSetGame(cv);
}

// Max over speed blocks of max |V_5D − V_CV| on that block.
double MaxBlockDifference(const VvGame& game, const VvCaptureRegion& vv, const VvCaptureGridSpec& spec,
                          const levelset::LevelSetOptions& solver, long* mismatches) {
  const std::size_t block = vv.grid.stride(1);
  double worst = 0.0;
  *mismatches = 0;
  for (int i = 0; i < vv.grid.nodes(0); ++i) {
    for (int j = 0; j < vv.grid.nodes(1); ++j) {
      const double vp = vv.grid.Coordinate(0, i), ve = vv.grid.Coordinate(1, j);
      const CaptureRegion cv =
          ComputeCaptureRegion(CvAt(game, vp, ve), vv.target, spec.position_heading, solver, RunContext{});
      const double* v = vv.values.data() + static_cast<std::size_t>(i) * vv.grid.stride(0) +
                        static_cast<std::size_t>(j) * block;
      for (std::size_t n = 0; n < block; ++n) {
        if (v[n] != cv.values[n]) ++*mismatches;
        worst = std::max(worst, std::abs(v[n] - cv.values[n]));
      }
    }
  }
  return worst;
}

// With thrust and drag zero (V̇ ≡ 0, α_V = 0) the speed blocks do not interact: each evolves
// by the CV scheme at its speeds. Bit-identical needs the same steps and the same dissipation
// on each block: local LF (α per node) and a fixed step (max_step below every CFL step; the
// CFL step is the grid maximum, which the 5-D grid takes over all blocks). With global LF
// the 5-D α is the maximum over all blocks, so the blocks differ by more dissipation.
TEST(VvCaptureRegionTest, WithoutSpeedDynamicsEverySpeedBlockIsTheCvRegionBitForBit) {
  const VvGame game = testing::ZeroSpeedDynamicsGame();
  const VvCaptureGridSpec spec = TinySpec(600.0, 900.0);
  levelset::LevelSetOptions solver;
  solver.dissipation = levelset::Dissipation::kLocal;
  solver.horizon = 3.0;
  solver.max_step = 0.02;
  const VvCaptureRegion vv = ComputeVvCaptureRegion(game, TargetOf(game), spec, solver, RunContext{});
  ASSERT_EQ(vv.summary.status, Status::kOk) << vv.summary.message;
  EXPECT_EQ(vv.summary.steps, 150);
  long mismatches = 0;
  EXPECT_EQ(MaxBlockDifference(game, vv, spec, solver, &mismatches), 0.0);
  EXPECT_EQ(mismatches, 0);

  // Global LF, CFL steps: not identical; the figure is recorded in docs/LEVELSET.md.
  levelset::LevelSetOptions global;
  global.horizon = 3.0;
  const VvCaptureRegion vv_global = ComputeVvCaptureRegion(game, TargetOf(game), spec, global, RunContext{});
  const double diff = MaxBlockDifference(game, vv_global, spec, global, &mismatches);
  std::printf("global LF, CFL steps: max |V_5D - V_CV| = %.3g ft over %ld of %zu nodes differing\n", diff,
              mismatches, vv_global.grid.size());
  EXPECT_LT(diff, 200.0);  // a fraction of a 500 ft cell: extra dissipation, not a different game
}

TEST(VvCaptureRegionTest, MirrorSymmetricAndSlicesAreTheBlocks) {
  const VvGame game = ChapterSixGame();
  const VvCaptureGridSpec spec = TinySpec(0.0, 0.0);  // the validity boxes
  levelset::LevelSetOptions solver;
  solver.horizon = 3.0;
  const VvCaptureRegion vv = ComputeVvCaptureRegion(game, TargetOf(game), spec, solver, RunContext{});
  ASSERT_EQ(vv.summary.status, Status::kOk) << vv.summary.message;
  EXPECT_EQ(vv.grid.axis(0).min, game.pursuer.aircraft().MinSpeed());
  EXPECT_EQ(vv.grid.axis(0).max, game.pursuer.aircraft().MaxSpeed());

  // V(X, Y, ψ, Vp, Ve) = V(X, −Y, −ψ, Vp, Ve) at the nodes (the grid is symmetric).
  const levelset::Grid& g = vv.grid;
  double worst = 0.0, scale = 0.0;
  for (std::size_t n = 0; n < g.size(); ++n) {
    levelset::Grid::Index idx = g.MultiIndex(n);
    idx[3] = g.nodes(3) - 1 - idx[3];
    idx[4] = g.nodes(4) - 1 - idx[4];
    worst = std::max(worst, std::abs(vv.values[n] - vv.values[g.FlatIndex(idx)]));
    scale = std::max(scale, std::abs(vv.values[n]));
  }
  std::printf("mirror symmetry: max |V(Y, psi) - V(-Y, -psi)| = %.3g ft (max |V| %.4g ft)\n", worst, scale);
  EXPECT_LE(worst, 1e-9 * scale);

  // At node speeds a slice is its block exactly; between nodes, the bilinear mix.
  const std::size_t block = g.stride(1);
  const double vp1 = g.Coordinate(0, 1), vp2 = g.Coordinate(0, 2), ve3 = g.Coordinate(1, 3);
  const CaptureRegion at_node = vv.SliceAtSpeeds(vp1, ve3);
  ASSERT_EQ(at_node.values.size(), block);
  const double* b13 = vv.values.data() + 1 * g.stride(0) + 3 * block;
  const double* b23 = vv.values.data() + 2 * g.stride(0) + 3 * block;
  for (std::size_t n = 0; n < block; ++n) ASSERT_EQ(at_node.values[n], b13[n]);
  EXPECT_EQ(at_node.game.pursuer_speed, vp1);
  EXPECT_EQ(at_node.game.pursuer_max_turn, game.gravity_ft_s2 * game.pursuer.MaxTurnControl(vp1) / vp1);
  const CaptureRegion mid = vv.SliceAtSpeeds(0.75 * vp1 + 0.25 * vp2, ve3);
  for (std::size_t n = 0; n < block; ++n) ASSERT_NEAR(mid.values[n], 0.75 * b13[n] + 0.25 * b23[n], 1e-9);
  // The 3-D readers work on a slice unchanged, and the 5-D interpolant agrees with the slice.
  const PAxisCapture axis = PAxisInterval(at_node);
  EXPECT_TRUE(axis.found);
  EXPECT_DOUBLE_EQ(vv.ValueAt(-4000.0, 1000.0, 0.3, vp1, ve3), at_node.ValueAt(-4000.0, 1000.0, 0.3));
  EXPECT_GT(vv.CaptureVolume(), 0.0);
  EXPECT_TRUE(vv.InGrid(-4000.0, 0.0, 0.0, vp1, ve3));
  EXPECT_FALSE(vv.InGrid(-4000.0, 0.0, 0.0, g.axis(0).max + 1.0, ve3));
  EXPECT_FALSE(vv.InGrid(-4000.0, 0.0, 2.0, vp1, ve3));  // ψ beyond ±90°
}

TEST(VvCaptureRegionTest, RejectsInvalidSpecs) {
  const VvGame game = ChapterSixGame();
  std::string error;
  VvCaptureGridSpec spec;
  EXPECT_TRUE(spec.IsValid(&error)) << error;
  spec.pursuer_speed_nodes = 4;
  EXPECT_FALSE(spec.IsValid(&error));
  spec = VvCaptureGridSpec{};
  spec.evader_speed_min_ft_s = 900.0;
  spec.evader_speed_max_ft_s = 800.0;
  EXPECT_FALSE(spec.IsValid(&error));
  spec = VvCaptureGridSpec{};
  spec.pursuer_speed_max_ft_s = 2000.0;  // beyond the Mach limit
  EXPECT_TRUE(spec.IsValid(&error));
  EXPECT_THROW(spec.MakeGrid(game), std::invalid_argument);
  levelset::LevelSetOptions solver;
  EXPECT_THROW(ComputeVvCaptureRegion(game, TargetOf(game), spec, solver, RunContext{}), std::invalid_argument);
}

// The chapter VI game on a coarse 5-D grid (500 ft, 10°, 5 × 5 speeds over the validity
// boxes, to τ = 24 s): the slice at the end speeds against the CV region at the same speeds,
// and forward checks of states well inside / outside the VV slice. The boresight tolerance
// is δ = 10°, one ψ cell: with the thesis's 2° the terminal set is thinner than a cell and
// the simulated (exact) target is much harder to hit than the grid's. About 15–30 s in
// Release on two shared cores.
TEST(VvCaptureRegionTest, ChapterSixSliceAgainstCvAndEngagements) {
  if (testing::kSanitized || !testing::kOptimised) GTEST_SKIP() << "minutes without optimisation; Release only";
  const VvGame game = ChapterSixGame();
  CaptureTarget target = TargetOf(game);
  target.boresight_tolerance_rad = 10.0 * kPi / 180.0;
  VvCaptureGridSpec spec;
  spec.position_heading.x_nodes = 17;
  spec.position_heading.y_nodes = 25;
  spec.position_heading.psi_nodes = 19;
  spec.pursuer_speed_nodes = spec.evader_speed_nodes = 5;
  levelset::LevelSetOptions solver;
  solver.horizon = 24.0;  // the CV region has converged by τ ≈ 18 s on this grid
  solver.convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  solver.convergence_window = 2.0;
  const VvCaptureRegion vv = ComputeVvCaptureRegion(game, target, spec, solver, RunContext{});
  ASSERT_EQ(vv.summary.status, Status::kOk) << vv.summary.message;
  const double vp = game.pursuer_speed_tf_ft_s, ve = game.evader_speed_tf_ft_s;
  const CaptureRegion slice = vv.SliceAtSpeeds(vp, ve);
  const CaptureRegion cv = ComputeCaptureRegion(LevelSetGame(TerminalCvGame(game)), target, spec.position_heading,
                                                solver, RunContext{});
  const PAxisCapture a_vv = PAxisInterval(slice), a_cv = PAxisInterval(cv);
  ASSERT_TRUE(a_vv.found);
  ASSERT_TRUE(a_cv.found);
  std::printf("VV slice (%g, %g): rear p %.1f ft, front p %.1f ft, volume %.4g ft^2 rad, converged %d at %.1f s\n",
              vp, ve, a_vv.rear_p_ft, a_vv.front_p_ft, slice.CaptureVolume(), vv.summary.converged ? 1 : 0,
              vv.summary.t_reached);
  std::printf("CV region:          rear p %.1f ft, front p %.1f ft, volume %.4g ft^2 rad, converged %d at %.1f s\n",
              a_cv.rear_p_ft, a_cv.front_p_ft, cv.CaptureVolume(), cv.summary.converged ? 1 : 0,
              cv.summary.t_reached);
  // Both contain the target's stretch of the p axis, and the regions are of one size.
  EXPECT_LT(a_vv.rear_p_ft, 0.0);
  EXPECT_GT(slice.CaptureVolume(), 0.5 * cv.CaptureVolume());
  EXPECT_LT(slice.CaptureVolume(), 2.0 * cv.CaptureVolume());

  // Forward checks over the level set's horizon (the region is the τ = 24 s capture set): P's
  // optimal VV feedback captures from well inside against every E strategy; E's escapes from
  // well outside against every P strategy. A run that stops because a speed leaves the
  // validity box (P flying straight reaches Mach 0.9 in 6 s) has no outcome in the model:
  // counted, printed, and allowed for at most half of the runs.
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> ux(-8500, -1500), uy(-5500, 5500), upsi(-80 * kPi / 180, 80 * kPi / 180);
  EngagementOptions options;
  options.horizon_s = solver.horizon;
  options.sample_spacing_s = options.horizon_s;
  options.step_s = 0.02;
  int inside = 0, outside = 0, tries = 0, runs = 0, out_of_domain = 0;
  while ((inside < 3 || outside < 3) && ++tries < 5000) {
    const EBodyState s{ux(rng), uy(rng), upsi(rng)};
    const bool captured_set = vv.ValueAt(s.x_ft, s.y_ft, s.psi_rad, vp, ve) <= 0.0;
    if (captured_set ? inside >= 3 : outside >= 3) continue;
    // Two (X, Y, ψ) cells from the slice's boundary (the 5-D test would span most of the
    // speed box on 5 speed nodes).
    if (slice.NearBoundary(s.x_ft, s.y_ft, s.psi_rad, 2)) continue;
    ++(captured_set ? inside : outside);
    for (Strategy other : kAllStrategies) {
      options.pursuer = captured_set ? Strategy::kOptimal : other;
      options.evader = captured_set ? other : Strategy::kOptimal;
      const EngagementResult r = SimulateVvEngagement(game, target, &vv, s, vp, ve, options, RunContext{});
      ++runs;
      const std::string what = "(" + std::to_string(s.x_ft) + ", " + std::to_string(s.y_ft) + ", " +
                               std::to_string(s.psi_rad) + ") P " + StrategyToString(options.pursuer) + " E " +
                               StrategyToString(options.evader) + ": " + r.message;
      if (r.status == Status::kOutOfDomain) {
        ++out_of_domain;
        std::printf("no outcome: %s\n", what.c_str());
        continue;
      }
      EXPECT_EQ(r.captured, captured_set) << what;
    }
  }
  EXPECT_EQ(inside, 3);
  EXPECT_EQ(outside, 3);
  EXPECT_LE(2 * out_of_domain, runs);
  std::printf("engagements: %d inside, %d outside, %d of %d runs stopped at the speed box\n", inside, outside,
              out_of_domain, runs);
}

}  // namespace
}  // namespace pkbarrier::capture
