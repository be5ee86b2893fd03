// The terminal set of the capture-region game (capture_target.h; SPEC §2, §6).
#include <cmath>

#include <gtest/gtest.h>

#include "pkbarrier/capture/capture_target.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRounding = 1e-9;  // ft or rad: closed-form values computed in double

TEST(CaptureTargetTest, OffBoresightAngleGeometry) {
  // P behind E on the p axis: ε = −ψ (the angle from P's velocity to the line of sight).
  for (double psi : {-0.3, 0.0, 0.02, 1.0}) EXPECT_CLOSE(OffBoresightAngle(-4000.0, 0.0, psi), -psi, kRounding);
  // P anywhere, heading straight at E: ε = 0.
  for (double x : {-3000.0, 2000.0}) {
    for (double y : {-1500.0, 800.0}) EXPECT_CLOSE(OffBoresightAngle(x, y, std::atan2(-y, -x)), 0.0, kRounding);
  }
  // Heading straight away from E: |ε| = π.
  EXPECT_CLOSE(std::abs(OffBoresightAngle(-3000.0, 0.0, kPi)), kPi, kRounding);
  // Agrees with the thesis's cross-product residual: sin ε ∝ x1 sin x3 − x2 cos x3 with
  // E at the origin heading 0 (E-body = earth frame).
  const double x = -2500.0, y = 700.0, psi = 0.4;
  const double residual = x * std::sin(psi) - y * std::cos(psi);
  EXPECT_CLOSE(std::sin(OffBoresightAngle(x, y, psi)) * std::hypot(x, y), residual, 1e-6);
}

TEST(CaptureTargetTest, PkBoresightTargetIsTheIntersection) {
  CaptureTarget t;  // contour a = 2000 (P_K = 5/9), offset 5000, K = 2, δ = 2°
  const double delta = t.boresight_tolerance_rad;
  // On the p axis at ψ = 0 the contour part is |p| − a: zero at p = ±a.
  EXPECT_CLOSE(t.Evaluate(-5000.0 + 2000.0, 0.0, 0.0), 0.0, kRounding);
  EXPECT_CLOSE(t.Evaluate(-5000.0 - 2000.0, 0.0, 0.0), 0.0, kRounding);
  EXPECT_CLOSE(t.Evaluate(-5000.0, 0.0, 0.0), std::max(-2000.0, -t.angle_scale_ft * delta), kRounding);
  // The boresight part bounds the set in ψ: |ψ| ≤ δ on the axis.
  EXPECT_TRUE(t.Contains(-5000.0, 0.0, 0.99 * delta));
  EXPECT_FALSE(t.Contains(-5000.0, 0.0, 1.01 * delta));
  // Outside the ellipse (q semi-axis K·a = 4000) even when boresighted.
  EXPECT_TRUE(t.Contains(-5000.0, 3900.0, std::atan2(-3900.0, 5000.0)));
  EXPECT_FALSE(t.Contains(-5000.0, 4100.0, std::atan2(-4100.0, 5000.0)));
  // The angle scale changes l but not its zero set.
  CaptureTarget scaled = t;
  scaled.angle_scale_ft = 50000.0;
  for (double psi : {0.5 * delta, 1.5 * delta}) {
    EXPECT_EQ(t.Contains(-4000.0, 0.0, psi), scaled.Contains(-4000.0, 0.0, psi));
  }
  EXPECT_CLOSE(t.POffsetFt(), 5000.0, 0.0);
}

TEST(CaptureTargetTest, CircleAndValidation) {
  CaptureTarget c;
  c.shape = TargetShape::kCircle;
  c.radius_ft = 5.0;
  EXPECT_CLOSE(c.Evaluate(3.0, 4.0, 1.0), 0.0, kRounding);
  EXPECT_CLOSE(c.Evaluate(0.0, 0.0, 1.0), -5.0, kRounding);
  EXPECT_CLOSE(c.POffsetFt(), 0.0, 0.0);
  std::string error;
  EXPECT_TRUE(c.IsValid(&error)) << error;
  c.radius_ft = -1.0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("radius_ft"), std::string::npos);
  CaptureTarget b;
  b.boresight_tolerance_rad = 2.0;
  EXPECT_FALSE(b.IsValid(&error));
  EXPECT_NE(error.find("boresight_tolerance_rad"), std::string::npos);
  TargetShape shape = TargetShape::kCircle;
  EXPECT_TRUE(StringToTargetShape("pk_boresight", &shape));
  EXPECT_EQ(shape, TargetShape::kPkBoresight);
  EXPECT_FALSE(StringToTargetShape("square", &shape));
}

}  // namespace
}  // namespace pkbarrier::capture
