#include "pkbarrier/partition.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier {
namespace {

const PartitionResult& ChapterFive() {
  static const PartitionResult r = ComputePartition(ChapterFiveGame());
  return r;
}

TEST(PartitionTest, PAxisIntervalIsFromXdsToXpb) {
  const PartitionResult& r = ChapterFive();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_DOUBLE_EQ(r.rear_p_ft, r.dispersal.x_ds.p_ft);
  EXPECT_DOUBLE_EQ(r.front_p_ft, 2000.0);
  EXPECT_LT(r.rear_p_ft, -2000.0);
}

// The band is symmetric in ψ (mirror trajectories) and narrows to ψ = 0 towards both ends.
TEST(PartitionTest, HeadingBandIsSymmetricAndLensShaped) {
  const PartitionResult& r = ChapterFive();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_GT(r.band.size(), 10u);
  double widest = 0.0;
  for (const HeadingBandBin& b : r.band) {
    EXPECT_CLOSE(b.heading_min_rad, -b.heading_max_rad, 1e-12);
    widest = std::max(widest, b.heading_max_rad);
  }
  EXPECT_GT(widest, 0.5);
  EXPECT_LT(r.band.front().heading_max_rad, widest);
  EXPECT_LT(r.band.back().heading_max_rad, widest);
  // Crossings that leave [x_DS, x_PB] are counted, not hidden. The one seen is the
  // straight-dash (on-arc) crossing, 0.15 ft behind x_DS at ψ = ∓0.054 (docs/NUMERICS.md).
  EXPECT_LE(r.crossings_outside_interval, 1);
  for (const CrossingPoint& c : r.crossings) {
    if (!c.within_interval) {
      EXPECT_GT(c.p_ft, r.rear_p_ft - 1.0) << "nu " << c.nu << " dwell " << c.dwell_s;
    }
  }
}

TEST(PartitionTest, ProjectionEnclosesTheContourAndXds) {
  const PartitionResult& r = ChapterFive();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_GT(r.projection.size(), 10u);
  auto inside = [&](double p, double q) {  // even-odd rule
    bool in = false;
    for (std::size_t i = 0, j = r.projection.size() - 1; i < r.projection.size(); j = i++) {
      const PqPoint& a = r.projection[i];
      const PqPoint& b = r.projection[j];
      if ((a.q_ft > q) != (b.q_ft > q) && p < (b.p_ft - a.p_ft) * (q - a.q_ft) / (b.q_ft - a.q_ft) + a.p_ft) in = !in;
    }
    return in;
  };
  EXPECT_TRUE(inside(0.0, 0.0));             // the P_K = 1 point
  EXPECT_TRUE(inside(r.rear_p_ft + 10.0, 0.0));
  EXPECT_FALSE(inside(r.rear_p_ft - 10.0, 0.0));
  EXPECT_FALSE(inside(0.0, 5000.0));
}

// (4-13) from first principles: on the circle, holding boresight needs exactly P's maximum
// turn rate. The line-of-sight rate is differentiated numerically from the dynamics.
TEST(PartitionTest, BupCircleFromFirstPrinciples) {
  const CvGame g = ChapterFiveGame();
  const BupCircle c = ClassicalBupCircle(g);
  EXPECT_CLOSE(c.radius_ft, 850.0 * 780.0 / (2 * kGravityFtS2 * g.pursuer_u_max), 1e-9);
  for (double ang : {0.3, 1.0, 2.0, 2.8}) {
    const double x1 = c.center_x1_ft + c.radius_ft * std::cos(ang);
    const double x2 = c.center_x2_ft + c.radius_ft * std::sin(ang);
    EXPECT_CLOSE(BupResidual(g, x1, x2), 0.0, 1e-6);
    const State x(x1, x2, BoresightHeading(x1, x2), 0.0);
    const double h = 1e-4;
    const State xp = x + h * CvDynamics(g, x, 0.0, 0.0), xm = x - h * CvDynamics(g, x, 0.0, 0.0);
    const double los_rate = (std::atan2(xp[1], xp[0]) - std::atan2(xm[1], xm[0])) / (2 * h);
    EXPECT_CLOSE(los_rate, g.PursuerMaxTurnRate(), 1e-6);
  }
}

}  // namespace
}  // namespace pkbarrier

namespace pkbarrier {
namespace {

// Reusing a cached dispersal result and end-point set gives the same partition.
TEST(PartitionTest, ReusingIntermediatesGivesTheSameResult) {
  const CvGame g = ChapterFiveGame();
  const PartitionOptions options;
  const DispersalResult d = FindDispersalPoint(g, options.dispersal);
  const EndPointSet e = FindEndPoints(g, options.band_nus, options.dispersal.end_points);
  const PartitionResult reused = ComputePartition(g, options, {}, &d, &e);
  const PartitionResult& fresh = ChapterFive();
  ASSERT_EQ(reused.status, Status::kOk);
  EXPECT_DOUBLE_EQ(reused.rear_p_ft, fresh.rear_p_ft);
  ASSERT_EQ(reused.crossings.size(), fresh.crossings.size());
  for (std::size_t i = 0; i < fresh.crossings.size(); ++i) {
    EXPECT_DOUBLE_EQ(reused.crossings[i].p_ft, fresh.crossings[i].p_ft);
    EXPECT_DOUBLE_EQ(reused.crossings[i].relative_heading_rad, fresh.crossings[i].relative_heading_rad);
  }
  EXPECT_EQ(reused.trajectories_integrated, fresh.trajectories_integrated);
}


// The new user's case (issue 12): both aircraft at 800 ft/s (F-4E at 20,000 ft). x_DS then
// lies ahead of x_PB (p = +12,080 against +2,000 ft): [x_DS, x_PB] is no interval, so none
// is claimed (the VV partition's rule), no crossing is "within" it, no p-q projection is
// drawn, the band covers the crossings' own p range, and the message says why.
TEST(PartitionTest, EqualSpeedsPutXdsAheadOfXpbSoNoIntervalIsClaimed) {
  const AircraftModel f4e(AircraftParameters{}, 20000.0);
  CvGame g = ChapterFiveGame();
  g.pursuer_speed_ft_s = g.evader_speed_ft_s = 800.0;
  g.pursuer_u_max = g.evader_u_max = f4e.MaxTurnControl(800.0);
  const PartitionResult r = ComputePartition(g);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_GT(r.rear_p_ft, r.front_p_ft);
  EXPECT_FALSE(r.interval_bounded_by_x_ds);
  EXPECT_TRUE(r.projection.empty());
  EXPECT_EQ(r.crossings_outside_interval, 0);
  EXPECT_NE(r.message.find("ahead of x_PB"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("no p-axis interval"), std::string::npos) << r.message;
  for (const CrossingPoint& c : r.crossings) EXPECT_FALSE(c.within_interval);
  if (!r.crossings.empty()) {
    double lo = r.crossings.front().p_ft, hi = lo;
    for (const CrossingPoint& c : r.crossings) lo = std::min(lo, c.p_ft), hi = std::max(hi, c.p_ft);
    EXPECT_DOUBLE_EQ(r.band_p_min_ft, lo);
    EXPECT_DOUBLE_EQ(r.band_p_max_ft, hi);
  }
  // The chapter V game still bounds its interval.
  EXPECT_TRUE(ChapterFive().interval_bounded_by_x_ds);
  EXPECT_TRUE(ChapterFive().message.empty()) << ChapterFive().message;
}

// Thesis ch. VII's 2.5 g evader against P at 3 g (docs/DESIGN_STUDY.md): a singular arc and
// an interval exist, but P outruns E and turns on a tighter radius (7939 against 8253 ft), and
// the level set and the engagements capture from behind x_DS too. The message says the
// interval need not bound the capture region; the chapter V game (P's radius the larger:
// 4584 against 4336 ft) has no such note (EqualSpeeds… above).
TEST(PartitionTest, AgainstAnOutTurnedEvaderTheMessageSaysTheIntervalNeedNotBoundTheRegion) {
  CvGame g = ChapterFiveGame();
  g.pursuer_u_max = std::sqrt(3.0 * 3.0 - 1.0);  // load factor 3: u = sqrt(n^2 - 1)
  g.evader_u_max = std::sqrt(2.5 * 2.5 - 1.0);   // 2.5
  const PartitionResult r = ComputePartition(g);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_TRUE(r.interval_bounded_by_x_ds);
  EXPECT_NEAR(r.rear_p_ft, -5173.4, 1.0);  // docs/data/design_study_evader.csv
  EXPECT_NE(r.message.find("need not bound the capture region"), std::string::npos) << r.message;
  const double radius_p = g.pursuer_speed_ft_s / g.PursuerMaxTurnRate();
  const double radius_e = g.evader_speed_ft_s / g.EvaderMaxTurnRate();
  EXPECT_NEAR(radius_p, 850.0 * 850.0 / (g.gravity_ft_s2 * std::sqrt(8.0)), 1e-9);
  EXPECT_NEAR(radius_e, 780.0 * 780.0 / (g.gravity_ft_s2 * std::sqrt(5.25)), 1e-9);
  EXPECT_LT(radius_p, radius_e);
  EXPECT_NE(r.message.find("(7939.4 ft against 8252.9 ft)"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace pkbarrier
