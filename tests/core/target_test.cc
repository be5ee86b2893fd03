#include "pkbarrier/target.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pkbarrier/endpoints.h"
#include "test_util.h"

namespace pkbarrier {
namespace {

// Central differences with steps 1e-2 ft and 1e-5 rad: truncation ≲ 1e-9 and round-off
// ≲ 1e-10 of |∇φ| ~ 1e-3..30.
constexpr double kFiniteDifferenceTolerance = 1e-7;

TEST(TargetTest, PkOfTheThesisContours) {
  const PkContourModel m;
  EXPECT_CLOSE(PkFromSemiMinor(m, 2000.0), 5.0 / 9.0, 1e-15);
  EXPECT_CLOSE(PkFromSemiMinor(m, 3000.0), 0.0, 1e-15);
  EXPECT_CLOSE(SemiMinorFromPk(m, 5.0 / 9.0), 2000.0, 1e-9);
  EXPECT_THROW(SemiMinorFromPk(m, 0.0), std::invalid_argument);
  EXPECT_THROW(SemiMinorFromPk(m, 1.0), std::invalid_argument);
  EXPECT_THROW(SemiMinorFromPk(m, NAN), std::invalid_argument);
}

TEST(TargetTest, EBodyFrameIsARotationAboutTheOffset) {
  const PkContourModel m;
  const EBodyPosition pq = ToEBody(m, -5000.0, 0.0, 0.0);
  EXPECT_CLOSE(pq.p_ft, 0.0, 1e-12);
  EXPECT_CLOSE(pq.q_ft, 0.0, 1e-12);
  // E heading 90°: a point at x = (0, −5000) is directly behind E, at p = 0.
  const EBodyPosition behind = ToEBody(m, 0.0, -5000.0, M_PI / 2);
  EXPECT_CLOSE(behind.p_ft, 0.0, 1e-9);
  EXPECT_CLOSE(behind.q_ft, 0.0, 1e-9);
}

TEST(TargetTest, PhiGradientMatchesFiniteDifferences) {
  TerminalContour t;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-8000.0, 2000.0), ang(-M_PI, M_PI);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector4d x(pos(rng), pos(rng), ang(rng), ang(rng));
    const Eigen::Vector4d g = t.PhiGradient(x);
    for (int i = 0; i < 4; ++i) {
      const double h = i < 2 ? 1e-2 : 1e-5;
      Eigen::Vector4d xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double fd = (t.Phi(xp) - t.Phi(xm)) / (2 * h);
      EXPECT_CLOSE(g[i], fd, kFiniteDifferenceTolerance * std::max(1.0, std::abs(fd)));
    }
  }
}

// At x4 = 0 the transversality conditions are the printed (4-10).
TEST(TargetTest, TerminalCostateIsEquation410) {
  TerminalContour t;
  const double a2 = 2000.0 * 2000.0, nu = -0.7;
  const State x = ContourState(t, HalfPlane::kUpper, 1.3);
  const Costate l = TerminalCostate(t, x, nu);
  const double x1 = x[0], x2 = x[1];
  EXPECT_CLOSE(l[0], 2.0 / a2 * (x1 + 5000.0) + nu * x2 / (x1 * x1), 1e-15);
  EXPECT_CLOSE(l[1], x2 / (2 * a2) - nu / x1, 1e-15);
  EXPECT_CLOSE(l[2], nu / (std::cos(x[2]) * std::cos(x[2])), 1e-12);
  EXPECT_CLOSE(l[3], x2 * (3 * x1 + 20000.0) / (2 * a2), 1e-12);
}

TEST(TargetTest, BoresightBranchPointsAtTheEvader) {
  for (double x1 : {-6000.0, -3000.0, 100.0}) {
    for (double x2 : {-2500.0, 1.0, 3000.0}) {
      const double x3 = BoresightHeading(x1, x2);
      const Eigen::Vector4d x(x1, x2, x3, 0.0);
      EXPECT_CLOSE(BoresightResidual(x), 0.0, 1e-9);
      EXPECT_TRUE(IsBoresighted(x, 1e-9));
      // The velocity (cos x3, sin x3) points along −(x1, x2), at E.
      EXPECT_LT(x1 * std::cos(x3) + x2 * std::sin(x3), 0.0);
      // The principal branch satisfies tan x3 = x2/x1 too but points away from E.
      const Eigen::Vector4d wrong(x1, x2, std::atan2(x2, x1), 0.0);
      EXPECT_CLOSE(TanBoresightConstraint(wrong), 0.0, 1e-9);
      EXPECT_FALSE(IsBoresighted(wrong, 1e-3));
    }
  }
}

TEST(TargetTest, ContourStatesLieOnTheContour) {
  TerminalContour t;
  for (double th : {0.1, 1.0, 2.0, 3.0}) {
    for (HalfPlane h : {HalfPlane::kUpper, HalfPlane::kLower}) {
      const State x = ContourState(t, h, th);
      EXPECT_CLOSE(t.Phi(x), 1.0, 1e-12);
      EXPECT_CLOSE(t.PkAt(x), 5.0 / 9.0, 1e-12);
      EXPECT_TRUE(IsBoresighted(x, 1e-12));
    }
  }
}

}  // namespace
}  // namespace pkbarrier
