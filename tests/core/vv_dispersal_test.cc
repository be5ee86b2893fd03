#include "pkbarrier/vv/dispersal.h"

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vv_test_util.h"

namespace pkbarrier {
namespace {

// The reduction: the same plan integrated by the VV and the CV integrators; they differ
// by the integration error (measured 1e-9 ft in p; 1.2e-10 in λ4 ≈ 0.25, i.e. 5e-10
// relative, accumulated over the 3.9 s from t_f and the arc's restarts).
constexpr double kReductionPositionToleranceFt = 1e-6;
constexpr double kReductionCostateTolerance = 1e-9;
// ψ at the refined crossing (Brent on ν to 1e-12; dψ/dν ≈ 10).
constexpr double kCoHeadingToleranceRad = 1e-9;
// |H| along the x_DS trajectories, as in vv_backward_test.cc.
constexpr double kHamiltonianTolerance = 1e-8;

using testing::ZeroSpeedDynamicsGame;

TEST(VvDispersalTest, WithoutThrustAndDragReproducesTheChapterFiveDispersalPoint) {
  const VvDispersalResult r = FindVvDispersalPoint(ZeroSpeedDynamicsGame());
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.method, VvDispersalMethod::kSingularArc);
  const DispersalResult cv = FindDispersalPoint(ChapterFiveGame());
  ASSERT_EQ(cv.status, Status::kOk) << cv.message;
  EXPECT_CLOSE(r.nu, cv.arc.nu, 1e-12);
  EXPECT_CLOSE(r.p_ft, cv.x_ds.p_ft, kReductionPositionToleranceFt);
  EXPECT_CLOSE(r.t0_s, cv.x_ds.t0_s, 1e-9);
  for (int i = 0; i < 4; ++i) {
    EXPECT_CLOSE(r.x_ds[i], cv.x_ds.x[i], kReductionPositionToleranceFt);
    EXPECT_CLOSE(r.lambda_t0[i], cv.lambda_t0[i], kReductionCostateTolerance);
    EXPECT_CLOSE(r.lambda_t0_mirror[i], cv.lambda_t0_mirror[i], kReductionCostateTolerance);
  }
  // The chapter V figures (docs/NUMERICS.md): p = −2323.256 ft, λ(t0).
  EXPECT_CLOSE(r.p_ft, -2323.256, 1e-3);
  EXPECT_CLOSE(r.lambda_t0[0], -0.000464548, 1e-9);
  EXPECT_CLOSE(r.lambda_t0[1], 0.000435859, 1e-9);
  // The speed influence functions exist even with V̇ ≡ 0; the mirror shares them.
  EXPECT_LT(r.lambda_t0[4], 0.0);  // a faster P lowers φ
  EXPECT_GT(r.lambda_t0[5], 0.0);  // a faster E raises it
  EXPECT_CLOSE(r.lambda_t0_mirror[4], r.lambda_t0[4], 1e-12);
  EXPECT_CLOSE(r.lambda_t0_mirror[5], r.lambda_t0[5], 1e-12);
}

TEST(VvDispersalTest, ChapterSixDispersalPointIsCoHeadingOnThePAxis) {
  const VvGame g = ChapterSixGame();
  const VvDispersalResult r = FindVvDispersalPoint(g);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.method, VvDispersalMethod::kNuSearch);
  EXPECT_FALSE(r.candidates.empty());
  EXPECT_LE(std::abs(r.relative_heading_rad), kCoHeadingToleranceRad);
  EXPECT_LE(std::abs(r.q_ft), 1e-6);
  EXPECT_LE(r.trajectory.max_abs_hamiltonian, kHamiltonianTolerance);
  EXPECT_LE(r.mirror.max_abs_hamiltonian, kHamiltonianTolerance);
  // Equal states at the meeting point: the mirror lands on the same (p, q, ψ, V_p, V_e).
  EXPECT_EQ(r.mirror.termination, Termination::kQCrossing);
  const VvTrajectoryPoint& m = r.mirror.final_point();
  EXPECT_CLOSE(m.p_ft, r.p_ft, 1e-5);
  EXPECT_CLOSE(m.x[4], r.x_ds[4], 1e-7);
  EXPECT_CLOSE(m.x[5], r.x_ds[5], 1e-7);
  // Mirror costates: λ1, λ5, λ6 equal, λ2, λ3, λ4 opposite (Table I's note, SPEC §4).
  EXPECT_CLOSE(r.lambda_t0_mirror[0], r.lambda_t0[0], 1e-12);
  EXPECT_CLOSE(r.lambda_t0_mirror[1], -r.lambda_t0[1], 1e-12);
  EXPECT_CLOSE(r.lambda_t0_mirror[2], -r.lambda_t0[2], 1e-8);
  EXPECT_CLOSE(r.lambda_t0_mirror[4], r.lambda_t0[4], 1e-10);
  // The speeds stayed inside the model's validity.
  EXPECT_GT(r.trajectory.min_pursuer_speed_ft_s, g.pursuer.aircraft().MinSpeed());
  EXPECT_LE(r.trajectory.max_pursuer_speed_ft_s, g.pursuer.aircraft().MaxSpeed());
  EXPECT_GT(r.trajectory.min_evader_speed_ft_s, g.evader.aircraft().MinSpeed());
  EXPECT_LE(r.trajectory.max_evader_speed_ft_s, g.evader.aircraft().MaxSpeed());
}

TEST(VvDispersalTest, ReportsNoSolutionWhenTheSearchIntervalHoldsNone) {
  VvDispersalOptions o;
  o.nu_min = 0.05;  // every trajectory from these end points reaches Mach 0.9 first
  o.nu_max = 0.4;
  o.nu_samples = 8;
  const VvDispersalResult r = FindVvDispersalPoint(ChapterSixGame(), o);
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_NE(r.message.find("co-heading"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace pkbarrier
