// VV engagements (SimulateVvEngagement, engagement.h): with V̇ ≡ 0 they are the CV
// engagements; the speeds follow V̇ = (g/W)(T − D); leaving the speed box is reported.
#include <cmath>

#include <gtest/gtest.h>

#include "../vv_test_util.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/vv/game.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

CaptureTarget TargetOf(const VvGame& game) {
  CaptureTarget target;
  target.contour = game.target;
  return target;
}

TEST(VvEngagementTest, WithoutSpeedDynamicsIsTheCvEngagement) {
  const VvGame game = testing::ZeroSpeedDynamicsGame();
  const double vp = 850.0, ve = 780.0;
  CvGame cv = TerminalCvGame(game);
  cv.pursuer_speed_ft_s = vp;
  cv.evader_speed_ft_s = ve;
  const levelset::CvGameParameters cvp = LevelSetGame(cv);
  const EBodyState start{-6000.0, 2500.0, 0.4};
  for (Strategy p : {Strategy::kHardLeft, Strategy::kPurePursuit, Strategy::kLeadPursuit, Strategy::kStraight}) {
    for (Strategy e : {Strategy::kHardRight, Strategy::kPurePursuit, Strategy::kStraight}) {
      EngagementOptions o;
      o.pursuer = p;
      o.evader = e;
      o.horizon_s = 30.0;
      o.sample_spacing_s = 1.0;
      const EngagementResult a = SimulateVvEngagement(game, TargetOf(game), nullptr, start, vp, ve, o, RunContext{});
      const EngagementResult b = SimulateEngagement(cvp, TargetOf(game), nullptr, start, o, RunContext{});
      ASSERT_EQ(a.status, Status::kOk) << a.message;
      EXPECT_EQ(a.captured, b.captured);
      EXPECT_EQ(a.steps, b.steps);
      ASSERT_EQ(a.samples.size(), b.samples.size());
      for (std::size_t k = 0; k < a.samples.size(); ++k) {
        // ω = g u / V with u = ω V / g: equal to rounding.
        EXPECT_NEAR(a.samples[k].ebody.x_ft, b.samples[k].ebody.x_ft, 1e-6);
        EXPECT_NEAR(a.samples[k].ebody.y_ft, b.samples[k].ebody.y_ft, 1e-6);
        EXPECT_NEAR(a.samples[k].pursuer_turn_rate_rad_s, b.samples[k].pursuer_turn_rate_rad_s, 1e-12);
        EXPECT_EQ(a.samples[k].pursuer_speed_ft_s, vp);
        EXPECT_EQ(a.samples[k].evader_speed_ft_s, ve);
        EXPECT_EQ(b.samples[k].pursuer_speed_ft_s, vp);  // the CV engagement reports its speeds
        EXPECT_EQ(b.samples[k].evader_speed_ft_s, ve);
      }
    }
  }
}

TEST(VvEngagementTest, SpeedsFollowThrustMinusDragAndTheBoxIsEnforced) {
  const VvGame game = ChapterSixGame();
  EngagementOptions o;
  o.pursuer = Strategy::kHardLeft;  // u_max: more drag, P slows down
  o.evader = Strategy::kStraight;   // u = 0: T > D at 780 ft/s, E speeds up
  o.horizon_s = 2.0;
  o.sample_spacing_s = 2.0;
  const EngagementResult r =
      SimulateVvEngagement(game, TargetOf(game), nullptr, {-20000.0, 0.0, 0.0}, 850.0, 780.0, o, RunContext{});
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const EngagementSample& last = r.samples.back();
  const double vdot_p = game.pursuer.aircraft().SpeedRate(850.0, game.pursuer.MaxTurnControl(850.0));
  const double vdot_e = game.evader.aircraft().SpeedRate(780.0, 0.0);
  EXPECT_LT(vdot_p, 0.0);
  EXPECT_GT(vdot_e, 0.0);
  EXPECT_NEAR(last.pursuer_speed_ft_s - 850.0, 2.0 * vdot_p, 0.1 * std::abs(2.0 * vdot_p));
  EXPECT_NEAR(last.evader_speed_ft_s - 780.0, 2.0 * vdot_e, 0.1 * std::abs(2.0 * vdot_e));
  EXPECT_NEAR(last.pursuer_turn_rate_rad_s,
              game.gravity_ft_s2 * game.pursuer.MaxTurnControl(last.pursuer_speed_ft_s) / last.pursuer_speed_ft_s,
              1e-12);

  // E flying straight reaches the Mach limit in about 11 s: the run stops there, reported.
  o.horizon_s = 60.0;
  o.sample_spacing_s = 60.0;
  const EngagementResult mach =
      SimulateVvEngagement(game, TargetOf(game), nullptr, {-50000.0, 0.0, 0.0}, 850.0, 780.0, o, RunContext{});
  EXPECT_EQ(mach.status, Status::kOutOfDomain) << mach.message;
  EXPECT_NE(mach.message.find("evader speed"), std::string::npos) << mach.message;
  EXPECT_LE(mach.samples.back().evader_speed_ft_s, game.evader.aircraft().MaxSpeed());
  EXPECT_GT(mach.samples.back().t_s, 5.0);

  // A long hard turn bleeds P's speed below MinSpeed (E turns too, and slows less).
  o.evader = Strategy::kHardRight;
  o.horizon_s = 600.0;
  o.sample_spacing_s = 600.0;
  const EngagementResult slow =
      SimulateVvEngagement(game, TargetOf(game), nullptr, {-50000.0, 0.0, 0.0}, 500.0, 780.0, o, RunContext{});
  EXPECT_EQ(slow.status, Status::kOutOfDomain) << slow.message;
  EXPECT_FALSE(slow.captured);
  EXPECT_NE(slow.message.find("pursuer speed"), std::string::npos) << slow.message;
  EXPECT_GE(slow.samples.back().pursuer_speed_ft_s, game.pursuer.aircraft().MinSpeed());

  // A start outside the box is refused without a step.
  const EngagementResult fast =
      SimulateVvEngagement(game, TargetOf(game), nullptr, {-5000.0, 0.0, 0.0}, 2000.0, 780.0, o, RunContext{});
  EXPECT_EQ(fast.status, Status::kOutOfDomain);
  EXPECT_EQ(fast.steps, 0);

  o.pursuer = Strategy::kOptimal;
  EXPECT_THROW(SimulateVvEngagement(game, TargetOf(game), nullptr, {-5000.0, 0.0, 0.0}, 850.0, 780.0, o, RunContext{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier::capture
