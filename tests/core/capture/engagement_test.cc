// Closed-loop engagements (engagement.h): closed-form flights, the E-body frame against
// SPEC §6's relative dynamics, the pursuit laws, and the optimal feedback on air3D.
#include <cmath>

#include <gtest/gtest.h>

#include "pkbarrier/capture/engagement.h"
#include "air3d_fixture.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;

CaptureTarget Circle(double radius) {
  CaptureTarget t;
  t.shape = TargetShape::kCircle;
  t.radius_ft = radius;
  return t;
}

levelset::CvGameParameters Game(double vp, double ve, double wp, double we) {
  levelset::CvGameParameters g;
  g.pursuer_speed = vp;
  g.evader_speed = ve;
  g.pursuer_max_turn = wp;
  g.evader_max_turn = we;
  return g;
}

TEST(EngagementTest, StraightTailChaseCapturesAtTheClosingTime) {
  // P 1000 ft behind E, both straight: range closes at Vp − Ve = 70 ft/s; R = 300 ft.
  EngagementOptions o;
  o.pursuer = o.evader = Strategy::kStraight;
  const EngagementResult r =
      SimulateEngagement(Game(850, 780, 0.2, 0.2), Circle(300.0), nullptr, {-1000.0, 0.0, 0.0}, o, RunContext{});
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_TRUE(r.captured);
  // Linear l along a straight chase: the interpolated crossing is exact to rounding.
  EXPECT_CLOSE(r.capture_time_s, 700.0 / 70.0, 1e-9);
  EXPECT_CLOSE(r.samples.back().target_function_ft, 0.0, 70.0 * o.step_s);
}

TEST(EngagementTest, HardTurnsFlyCirclesAndTheEBodyStateObeysSpec6) {
  // Hard left for P, hard right for E: each flies a circle of radius V/ω in earth axes,
  // and the E-body state must follow Ẋ = Vp cos ψ − Ve + ω_e Y, Ẏ = Vp sin ψ − ω_e X,
  // ψ̇ = ω_p − ω_e, integrated here independently in the E-body frame.
  const levelset::CvGameParameters g = Game(850, 780, 0.18544, 0.17989);
  EngagementOptions o;
  o.pursuer = Strategy::kHardLeft;
  o.evader = Strategy::kHardRight;
  o.horizon_s = 2.0 * kPi / g.pursuer_max_turn;  // one full P circle
  o.step_s = 0.005;
  const EBodyState start{-4000.0, 1500.0, 0.3};
  const EngagementResult r = SimulateEngagement(g, Circle(1.0), nullptr, start, o, RunContext{});
  ASSERT_FALSE(r.captured);
  const EngagementSample& last = r.samples.back();
  // P is back at its start after one circle (RK4 error ~ (ωh)^4 per step, far below 1e-6 ft).
  EXPECT_CLOSE(last.pursuer_x_ft, start.x_ft, 1e-6);
  EXPECT_CLOSE(last.pursuer_y_ft, start.y_ft, 1e-6);
  // E's circle: centre (0, −Ve/ω_e), radius Ve/ω_e.
  const double re = g.evader_speed / g.evader_max_turn;
  EXPECT_CLOSE(std::hypot(last.evader_x_ft, last.evader_y_ft + re), re, 1e-6);
  const levelset::CvGameHamiltonian h(g);
  double x[3] = {start.x_ft, start.y_ft, start.psi_rad};
  const long n = std::lround(std::ceil(last.t_s / 0.001));
  const double dt = last.t_s / static_cast<double>(n);
  for (long i = 0; i < n; ++i) {
    auto f = [&](const double* s) { return h.Dynamics(s, g.pursuer_max_turn, -g.evader_max_turn); };
    const auto k1 = f(x);
    double s2[3], s3[3], s4[3];
    for (int d = 0; d < 3; ++d) s2[d] = x[d] + 0.5 * dt * k1[d];
    const auto k2 = f(s2);
    for (int d = 0; d < 3; ++d) s3[d] = x[d] + 0.5 * dt * k2[d];
    const auto k3 = f(s3);
    for (int d = 0; d < 3; ++d) s4[d] = x[d] + dt * k3[d];
    const auto k4 = f(s4);
    for (int d = 0; d < 3; ++d) x[d] += dt / 6.0 * (k1[d] + 2 * k2[d] + 2 * k3[d] + k4[d]);
  }
  EXPECT_CLOSE(last.ebody.x_ft, x[0], 1e-5);
  EXPECT_CLOSE(last.ebody.y_ft, x[1], 1e-5);
  EXPECT_CLOSE(std::remainder(last.ebody.psi_rad - x[2], 2.0 * kPi), 0.0, 1e-9);
}

TEST(EngagementTest, PursuitLawsCatchAStraightFlyingEvader) {
  // A faster, agile P abeam of a straight-flying E: both pursuit laws capture; lead pursuit
  // (collision course) no later than pure pursuit (a tail chase).
  const levelset::CvGameParameters g = Game(850, 600, 0.3, 0.2);
  EngagementOptions o;
  o.evader = Strategy::kStraight;
  o.horizon_s = 120.0;
  const EBodyState start{0.0, 6000.0, -kPi / 2.0};
  o.pursuer = Strategy::kPurePursuit;
  const EngagementResult pure = SimulateEngagement(g, Circle(500.0), nullptr, start, o, RunContext{});
  o.pursuer = Strategy::kLeadPursuit;
  const EngagementResult lead = SimulateEngagement(g, Circle(500.0), nullptr, start, o, RunContext{});
  ASSERT_TRUE(pure.captured);
  ASSERT_TRUE(lead.captured);
  EXPECT_LT(lead.capture_time_s, pure.capture_time_s);
  // Turn rates stay within the limits.
  for (const EngagementSample& s : pure.samples) EXPECT_LE(std::abs(s.pursuer_turn_rate_rad_s), g.pursuer_max_turn);
}

TEST(EngagementTest, OptimalFeedbackOnAir3d) {
  // air3D, coarse: a state well inside the computed region is captured by P's optimal
  // feedback against every E strategy; one well outside escapes E's optimal feedback
  // against every P strategy.
  const levelset::CvGameParameters g = Game(5, 5, 1, 1);
  const CaptureTarget target = Air3dTarget();
  const CaptureRegion region =
      ComputeCaptureRegion(g, target, Air3dGrid(53, 41, 48), Air3dSolver(3.0), RunContext{});
  ASSERT_EQ(region.summary.status, Status::kOk);
  const EBodyState inside{9.0, 0.5, kPi};  // ahead of E, head-on: inside the barrier (Merz tip 17.8)
  const EBodyState outside{-2.0, 9.0, 0.0};   // abeam, same heading, at ~9 ft: outside
  ASSERT_LT(region.ValueAt(inside.x_ft, inside.y_ft, inside.psi_rad), 0.0);
  ASSERT_GT(region.ValueAt(outside.x_ft, outside.y_ft, outside.psi_rad), 0.0);
  EngagementOptions o;
  o.horizon_s = 10.0;
  o.step_s = 0.005;
  for (Strategy e : kAllStrategies) {
    o.pursuer = Strategy::kOptimal;
    o.evader = e;
    const EngagementResult r = SimulateEngagement(g, target, &region, inside, o, RunContext{});
    EXPECT_TRUE(r.captured) << "E " << StrategyToString(e) << ": " << r.message;
  }
  for (Strategy p : kAllStrategies) {
    o.pursuer = p;
    o.evader = Strategy::kOptimal;
    const EngagementResult r = SimulateEngagement(g, target, &region, outside, o, RunContext{});
    EXPECT_FALSE(r.captured) << "P " << StrategyToString(p) << ": " << r.message;
  }
  o.pursuer = Strategy::kOptimal;
  EXPECT_THROW(SimulateEngagement(g, target, nullptr, inside, o, RunContext{}), std::invalid_argument);
}

TEST(EngagementTest, CancellationAndValidation) {
  CancellationToken token;
  token.RequestCancel();
  RunContext context;
  context.cancel = &token;
  EngagementOptions o;
  o.pursuer = o.evader = Strategy::kStraight;
  const EngagementResult r =
      SimulateEngagement(Game(850, 780, 0.2, 0.2), Circle(300.0), nullptr, {-5000.0, 0.0, 0.0}, o, context);
  EXPECT_EQ(r.status, Status::kCancelled);
  std::string error;
  o.step_s = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("step_s"), std::string::npos);
  Strategy s = Strategy::kOptimal;
  EXPECT_TRUE(StringToStrategy("lead_pursuit", &s));
  EXPECT_EQ(s, Strategy::kLeadPursuit);
  EXPECT_FALSE(StringToStrategy("barrel_roll", &s));
}

}  // namespace
}  // namespace pkbarrier::capture
