#include "pkbarrier/endpoints.h"

#include <cmath>

#include <gtest/gtest.h>

#include "pkbarrier/partition.h"
#include "test_util.h"

namespace pkbarrier {
namespace {

// Root tolerance 1e-13 rad in θ; H's slope in θ is O(1e-1), so |H(t_f)| ≲ 1e-13.
constexpr double kHamiltonianResidual = 1e-11;

std::vector<double> ThesisNus() {
  std::vector<double> nus;
  for (int i = 0; i <= 68; ++i) nus.push_back(-3.0 + 0.05 * i);
  return nus;
}

TEST(EndPointsTest, EveryRootSatisfiesTheTerminalConditions) {
  const CvGame g = ChapterFiveGame();
  const EndPointSet set = FindEndPoints(g, ThesisNus());
  EXPECT_EQ(set.status, Status::kOk);
  ASSERT_GT(set.points.size(), 100u);
  for (const EndPoint& ep : set.points) {
    EXPECT_LE(ep.hamiltonian_residual, kHamiltonianResidual);
    EXPECT_CLOSE(g.target.PkAt(ep.x), 5.0 / 9.0, 1e-12);  // on the contour
    EXPECT_TRUE(IsBoresighted(ep.x, 1e-12));
    EXPECT_DOUBLE_EQ(ep.x[3], 0.0);
    EXPECT_CLOSE(CvRotationInvariant(ep.x, ep.lambda), 0.0, 1e-12);
    EXPECT_CLOSE(CvOptimalHamiltonian(g, ep.x, ep.lambda), 0.0, kHamiltonianResidual);
  }
}

// Mirror symmetry (SPEC §3): the q < 0 roots at ν are the mirror images of the q > 0
// roots at −ν, found independently by the root finder in the other half plane.
TEST(EndPointsTest, MirrorSymmetryOfEndPoints) {
  const CvGame g = ChapterFiveGame();
  for (double nu : {-1.0, -0.3, -0.05, 0.0, 0.2, 0.4}) {
    const std::vector<EndPoint> upper = EndPointsForNu(g, HalfPlane::kUpper, nu);
    const std::vector<EndPoint> lower = EndPointsForNu(g, HalfPlane::kLower, -nu);
    ASSERT_EQ(upper.size(), lower.size()) << "nu = " << nu;
    for (std::size_t i = 0; i < upper.size(); ++i) {
      EXPECT_TRUE((MirrorState(upper[i].x) - lower[i].x).norm() < 1e-8) << "nu = " << nu;
      EXPECT_TRUE((MirrorCostate(upper[i].lambda) - lower[i].lambda).norm() < 1e-12);
    }
  }
}

TEST(EndPointsTest, ChapterFiveRootStructure) {
  const CvGame g = ChapterFiveGame();
  // ν = 0: one root per half plane, the envelope's boundary.
  const std::vector<EndPoint> zero = EndPointsForNu(g, HalfPlane::kUpper, 0.0);
  ASSERT_EQ(zero.size(), 1u);
  const EndPointSet set = FindEndPoints(g, {0.0});
  ASSERT_TRUE(set.upper_envelope.defined);
  EXPECT_CLOSE(set.upper_envelope.theta_min_rad, zero[0].theta_rad, 1e-12);
  // ν = −1: two roots (rear and front branches); ν = −3: none (listed, not dropped).
  EXPECT_EQ(EndPointsForNu(g, HalfPlane::kUpper, -1.0).size(), 2u);
  const EndPointSet none = FindEndPoints(g, {-3.0, -0.05});
  ASSERT_EQ(none.nus_without_root.size(), 1u);
  EXPECT_DOUBLE_EQ(none.nus_without_root[0], -3.0);
  EXPECT_FALSE(none.message.empty());
}

// At ν = 0, λ3(t_f) = 0: P's control comes from the sign of λ̇3 (SPEC §3).
TEST(EndPointsTest, ControlAtNuZeroComesFromLambdaRate) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, 0.0).at(0);
  EXPECT_DOUBLE_EQ(ep.lambda[2], 0.0);
  const double rate = CvCostateRate(g, ep.x, ep.lambda)[2];
  ASSERT_NE(rate, 0.0);
  // λ3(t_f − dt) = −λ̇3 dt, so u_p = −u_pmax sgn(−λ̇3) = u_pmax sgn(λ̇3).
  EXPECT_DOUBLE_EQ(ep.controls.pursuer, rate > 0 ? g.pursuer_u_max : -g.pursuer_u_max);
  EXPECT_DOUBLE_EQ(ep.controls.evader, g.evader_u_max);  // λ4 > 0 on this part of the contour
}

// Spurious roots need contour points inside the classical BUP circle (see the derivation
// in endpoints.cc): a slow-turning pursuer (0.05 rad/s, R ≈ 7800 ft) has them. Each one
// is flagged, and the independent forward integration confirms it: holding boresight,
// P_K rises until the ν = 0 locus, so P would not stop there.
TEST(EndPointsTest, SpuriousRootsAreFlaggedAndConfirmedForward) {
  CvGame g = ChapterFiveGame();
  g.pursuer_u_max = 0.05 * g.pursuer_speed_ft_s / g.gravity_ft_s2;
  std::vector<double> nus;
  for (int i = 0; i <= 40; ++i) nus.push_back(-10.0 + 0.5 * i);
  const EndPointSet set = FindEndPoints(g, nus);
  int spurious = 0;
  for (const EndPoint& ep : set.points) {
    EXPECT_EQ(ep.spurious, !ep.inside_envelope);
    EXPECT_EQ(ep.spurious, ep.forward.pk_increases) << "nu " << ep.nu << " theta " << ep.theta_rad;
    if (!ep.spurious) continue;
    ++spurious;
    EXPECT_GT(ep.forward.pk_gain, 0.0);
    EXPECT_LT(BupResidual(g, ep.x[0], std::abs(ep.x[1])), 0.0);  // inside the BUP circle
  }
  EXPECT_GT(spurious, 10);
  // The thesis's case has none: its contour lies outside the BUP circle.
  for (const EndPoint& ep : FindEndPoints(ChapterFiveGame(), ThesisNus()).points) {
    EXPECT_FALSE(ep.spurious);
    EXPECT_FALSE(ep.forward.pk_increases);
  }
}

TEST(EndPointsTest, LociTraceFigures4And5) {
  const CvGame g = ChapterFiveGame();
  const std::vector<EndPointLocus> loci = EndPointLoci(g, {-0.5, 0.0, 0.2}, {1000.0, 1500.0, 2000.0, 2500.0});
  ASSERT_EQ(loci.size(), 6u);
  for (const EndPointLocus& locus : loci) {
    ASSERT_FALSE(locus.points.empty());
    for (const EndPointLocusPoint& p : locus.points) {
      CvGame ga = g;
      ga.target.semi_minor_ft = p.semi_minor_ft;
      EXPECT_CLOSE(ga.target.PkAt(p.x), p.pk, 1e-12);
      EXPECT_EQ(p.x[1] > 0, locus.half_plane == HalfPlane::kUpper);
    }
  }
}

}  // namespace
}  // namespace pkbarrier
