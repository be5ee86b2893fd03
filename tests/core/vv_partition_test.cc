#include "pkbarrier/vv/partition.h"

#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vv_test_util.h"

namespace pkbarrier {
namespace {

using testing::ZeroSpeedDynamicsGame;

// The reduction: the same end points integrated by the VV and the CV integrators over up
// to 60 s of backward time; they differ by the integration error (vv_backward_test: 4e-6
// ft and 2e-9 rad over 60 s), and a crossing time differs by that error over the speed.
constexpr double kReductionPositionToleranceFt = 2e-5;
constexpr double kReductionHeadingToleranceRad = 1e-8;
constexpr double kReductionTimeToleranceS = 5e-8;
// |H| along a band trajectory (H = 0 at t_f). rtol = 1e-10 keeps the drift ≲ 1e-9 of H's
// term scale over the 44 s of the x_DS trajectory (1.4e-10, vv_dispersal_test); the band
// trajectories run up to 60 s through more arc restarts (bound ↔ interior, corner speed),
// and the worst measured is 1.1e-8 (ν = −1.9, branch 1), i.e. 1.4e-8 of the t_f term scale
// Σ|λ_i ẋ_i| = 0.78 (4e-8 of it at ν = −0.5). 5e-8 leaves a factor of 5 for other
// compilers' floating point (vv_backward_test's 1e-8 is for shorter trajectories).
constexpr double kHamiltonianTolerance = 5e-8;
// The mirror end point's trajectory, integrated, lands on the reflected crossing to the
// integration error (the two trajectories are integrated separately).
constexpr double kMirrorPositionToleranceFt = 1e-5;
constexpr double kMirrorToleranceRad = 1e-8;
constexpr double kMirrorSpeedToleranceFtS = 1e-7;

VvPartitionOptions ChapterSixOptions() {
  VvPartitionOptions o;
  o.band_sample_spacing_s = 0.05;  // so that each max |H| covers its whole trajectory
  return o;
}

const VvPartitionResult& ChapterSix() {
  static const VvPartitionResult r = ComputeVvPartition(ChapterSixGame(), ChapterSixOptions());
  return r;
}

// The main acceptance test: with V̇ ≡ 0 the VV partition's crossings are the CV
// partition's ν-family crossings (from_singular_arc == false) past the same minimum
// crossing time, at constant speeds, and its interval and projection are the CV ones.
TEST(VvPartitionTest, WithoutThrustAndDragReproducesTheChapterFiveNuFamilyCrossings) {
  const VvPartitionOptions vo;
  const VvPartitionResult vv = ComputeVvPartition(ZeroSpeedDynamicsGame(), vo);
  ASSERT_EQ(vv.status, Status::kOk) << vv.message;
  PartitionOptions co;
  co.singular_family_samples = 0;  // not traced by the VV partition (vv/partition.h)
  const PartitionResult cv = ComputePartition(ChapterFiveGame(), co);
  ASSERT_EQ(cv.status, Status::kOk) << cv.message;

  EXPECT_EQ(vv.dispersal.method, VvDispersalMethod::kSingularArc);
  EXPECT_TRUE(vv.interval_bounded_by_x_ds);
  EXPECT_CLOSE(vv.x_ds_p_ft, cv.rear_p_ft, 1e-6);
  EXPECT_DOUBLE_EQ(vv.front_p_ft, cv.front_p_ft);
  EXPECT_DOUBLE_EQ(vv.band_p_min_ft, vv.x_ds_p_ft);
  EXPECT_DOUBLE_EQ(vv.band_p_max_ft, vv.front_p_ft);
  EXPECT_EQ(vv.trajectories_out_of_domain, 0);  // the speeds never change

  std::map<std::pair<double, int>, const VvCrossingPoint*> by_end_point;
  for (const VvCrossingPoint& c : vv.crossings) {
    if (!c.mirrored) by_end_point[{c.nu, c.branch}] = &c;
  }
  const double min_time = vo.dispersal.min_crossing_time_s;
  int matched = 0, cv_within_min_time = 0;
  double worst_p = 0.0, worst_psi = 0.0;
  for (const CrossingPoint& c : cv.crossings) {
    if (c.mirrored || c.from_singular_arc) continue;
    const auto it = by_end_point.find({c.nu, c.branch});
    if (c.t_s >= -min_time) {
      // The end point's own neighbourhood: the VV partition takes a later crossing.
      ++cv_within_min_time;
      if (it != by_end_point.end()) {
        EXPECT_LT(it->second->t_s, -min_time);
      }
      continue;
    }
    ASSERT_NE(it, by_end_point.end()) << "nu " << c.nu << " branch " << c.branch;
    const VvCrossingPoint& v = *it->second;
    EXPECT_CLOSE(v.p_ft, c.p_ft, kReductionPositionToleranceFt) << "nu " << c.nu;
    EXPECT_CLOSE(v.relative_heading_rad, c.relative_heading_rad, kReductionHeadingToleranceRad) << "nu " << c.nu;
    EXPECT_CLOSE(v.t_s, c.t_s, kReductionTimeToleranceS) << "nu " << c.nu;
    EXPECT_EQ(v.within_interval, c.within_interval) << "nu " << c.nu;
    EXPECT_EQ(v.pursuer_speed_ft_s, 850.0);
    EXPECT_EQ(v.evader_speed_ft_s, 780.0);
    worst_p = std::max(worst_p, std::abs(v.p_ft - c.p_ft));
    worst_psi = std::max(worst_psi, std::abs(v.relative_heading_rad - c.relative_heading_rad));
    ++matched;
  }
  EXPECT_GT(matched, 50);
  std::cout << "reduction: " << matched << " crossings matched (max |dp| " << worst_p << " ft, |dpsi| " << worst_psi
            << " rad), " << cv_within_min_time << " CV crossings within " << min_time << " s of t_f\n";
  // Every VV crossing comes from an end point whose trajectory the CV partition traced.
  std::set<std::pair<double, int>> cv_end_points;
  for (const CrossingPoint& c : cv.crossings) cv_end_points.insert({c.nu, c.branch});
  for (const auto& [key, v] : by_end_point) EXPECT_EQ(cv_end_points.count(key), 1u) << "nu " << key.first;

  // The projection is the CV one: the same trajectories' samples and the same contour arc.
  ASSERT_EQ(vv.projection.size(), cv.projection.size());
  for (std::size_t i = 0; i < cv.projection.size(); ++i) {
    EXPECT_CLOSE(vv.projection[i].p_ft, cv.projection[i].p_ft, kReductionPositionToleranceFt);
    EXPECT_CLOSE(vv.projection[i].q_ft, cv.projection[i].q_ft, kReductionPositionToleranceFt);
  }
}

TEST(VvPartitionTest, ChapterSixDispersalPointLiesAheadOfXpbSoNoIntervalIsClaimed) {
  const VvPartitionResult& r = ChapterSix();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.dispersal.method, VvDispersalMethod::kNuSearch);
  EXPECT_DOUBLE_EQ(r.x_ds_p_ft, r.dispersal.p_ft);
  EXPECT_DOUBLE_EQ(r.front_p_ft, 2000.0);
  EXPECT_GT(r.x_ds_p_ft, r.front_p_ft);
  EXPECT_FALSE(r.interval_bounded_by_x_ds);
  EXPECT_TRUE(r.projection.empty());
  EXPECT_EQ(r.crossings_outside_interval, 0);
  EXPECT_NE(r.message.find("ahead of x_PB"), std::string::npos) << r.message;
  ASSERT_FALSE(r.crossings.empty());
  // The band covers exactly the crossings' p range; the sides of x_DS are counted.
  double lo = r.crossings.front().p_ft, hi = lo;
  int ahead = 0;
  for (const VvCrossingPoint& c : r.crossings) {
    lo = std::min(lo, c.p_ft);
    hi = std::max(hi, c.p_ft);
    EXPECT_FALSE(c.within_interval);
    EXPECT_EQ(c.ahead_of_x_ds, c.p_ft >= r.x_ds_p_ft);
    if (!c.mirrored && c.ahead_of_x_ds) ++ahead;
  }
  EXPECT_DOUBLE_EQ(r.band_p_min_ft, lo);
  EXPECT_DOUBLE_EQ(r.band_p_max_ft, hi);
  EXPECT_EQ(r.crossings_ahead_of_x_ds, ahead);
  EXPECT_EQ(r.crossings_ahead_of_x_ds + r.crossings_behind_x_ds, static_cast<int>(r.crossings.size() / 2));
  // Every band trajectory is accounted for; many reach Mach 0.9 first (§4 of the doc).
  EXPECT_EQ(static_cast<int>(r.crossings.size() / 2) + r.trajectories_out_of_domain +
                r.trajectories_without_crossing + r.trajectories_failed,
            r.trajectories_integrated);
  EXPECT_GT(r.trajectories_out_of_domain, 0);
  EXPECT_EQ(r.trajectories_failed, 0);
  ASSERT_FALSE(r.band.empty());
  EXPECT_DOUBLE_EQ(r.band.front().p_min_ft, lo);
  EXPECT_DOUBLE_EQ(r.band.back().p_max_ft, hi);
}

TEST(VvPartitionTest, HamiltonianVanishesAlongTheBandTrajectories) {
  const VvPartitionResult& r = ChapterSix();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_FALSE(r.crossings.empty());
  for (const VvCrossingPoint& c : r.crossings) {
    EXPECT_LE(c.max_abs_hamiltonian, kHamiltonianTolerance) << "nu " << c.nu << " branch " << c.branch;
    EXPECT_LE(std::abs(c.hamiltonian), c.max_abs_hamiltonian);
  }
}

TEST(VvPartitionTest, SpeedsOfEveryCrossingLieWithinTheModelsValidity) {
  const VvGame g = ChapterSixGame();
  const VvPartitionResult& r = ChapterSix();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  for (const VvCrossingPoint& c : r.crossings) {
    EXPECT_TRUE(g.pursuer.aircraft().IsSpeedValid(c.pursuer_speed_ft_s)) << c.pursuer_speed_ft_s;
    EXPECT_TRUE(g.evader.aircraft().IsSpeedValid(c.evader_speed_ft_s)) << c.evader_speed_ft_s;
    EXPECT_LT(c.t_s, -ChapterSixOptions().dispersal.min_crossing_time_s);
    EXPECT_EQ(c.end_speeds.pursuer_ft_s, g.pursuer_speed_tf_ft_s);
    EXPECT_EQ(c.end_speeds.evader_ft_s, g.evader_speed_tf_ft_s);
  }
  // Each bin's speed range holds the speeds of its crossings.
  for (const VvHeadingBandBin& b : r.band) {
    for (const VvCrossingPoint& c : r.crossings) {
      if (c.p_ft < b.p_min_ft || c.p_ft > b.p_max_ft) continue;
      EXPECT_GE(c.pursuer_speed_ft_s, b.pursuer_speed_min_ft_s);
      EXPECT_LE(c.pursuer_speed_ft_s, b.pursuer_speed_max_ft_s);
      EXPECT_GE(c.evader_speed_ft_s, b.evader_speed_min_ft_s);
      EXPECT_LE(c.evader_speed_ft_s, b.evader_speed_max_ft_s);
      EXPECT_GE(c.relative_heading_rad, b.heading_min_rad);
      EXPECT_LE(c.relative_heading_rad, b.heading_max_rad);
    }
  }
}

// The mirror of a crossing is the reflected point (p, −ψ, V_p, V_e); checked against the
// mirror end point's own integrated trajectory for every other computed crossing.
TEST(VvPartitionTest, CrossingsAreMirrorSymmetric) {
  const VvGame g = ChapterSixGame();
  const VvPartitionOptions o = ChapterSixOptions();
  const VvPartitionResult& r = ChapterSix();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_EQ(r.crossings.size() % 2, 0u);
  for (std::size_t i = 0; i < r.crossings.size(); i += 2) {
    const VvCrossingPoint &c = r.crossings[i], &m = r.crossings[i + 1];
    ASSERT_FALSE(c.mirrored);
    ASSERT_TRUE(m.mirrored);
    EXPECT_EQ(m.p_ft, c.p_ft);
    EXPECT_EQ(m.relative_heading_rad, -c.relative_heading_rad);
    EXPECT_EQ(m.pursuer_speed_ft_s, c.pursuer_speed_ft_s);
    EXPECT_EQ(m.evader_speed_ft_s, c.evader_speed_ft_s);
  }
  for (const VvHeadingBandBin& b : r.band) EXPECT_CLOSE(b.heading_min_rad, -b.heading_max_rad, 1e-12);

  const CvGame cv = TerminalCvGame(g);
  VvBackwardIntegrator integrator;
  VvBackwardOptions bo = o.dispersal.integration;
  bo.common.horizon_s = o.band_horizon_s;
  bo.common.sample_spacing_s = 0.0;
  bo.common.stop_at_q_crossing = 2;
  int checked = 0;
  for (std::size_t i = 0; i < r.crossings.size(); i += 4) {
    const VvCrossingPoint& c = r.crossings[i];
    const std::vector<EndPoint> eps = EndPointsForNu(cv, HalfPlane::kUpper, c.nu, o.dispersal.end_points);
    ASSERT_GT(eps.size(), static_cast<std::size_t>(c.branch));
    const EndPoint& ep = eps[static_cast<std::size_t>(c.branch)];
    const VvState xm = VvMirrorState(ToVvState(ep.x, g.pursuer_speed_tf_ft_s, g.evader_speed_tf_ft_s));
    const VvCostate lm = VvMirrorCostate(ToVvCostate(ep.lambda));
    const VvTrajectory tr = integrator.Integrate(g, xm, lm, VvTerminalControls(g, xm, lm), bo);
    const VvTrajectoryEvent* e = nullptr;
    for (const VvTrajectoryEvent& ev : tr.events) {
      if (ev.kind == EventKind::kQCrossing && ev.point.t_s < -o.dispersal.min_crossing_time_s) {
        e = &ev;
        break;
      }
    }
    ASSERT_NE(e, nullptr) << "nu " << c.nu;
    EXPECT_CLOSE(e->point.p_ft, c.p_ft, kMirrorPositionToleranceFt) << "nu " << c.nu;
    EXPECT_CLOSE(e->point.relative_heading_rad, -c.relative_heading_rad, kMirrorToleranceRad) << "nu " << c.nu;
    EXPECT_CLOSE(e->point.x[4], c.pursuer_speed_ft_s, kMirrorSpeedToleranceFtS);
    EXPECT_CLOSE(e->point.x[5], c.evader_speed_ft_s, kMirrorSpeedToleranceFtS);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(VvPartitionTest, ReusingIntermediatesGivesTheSameResult) {
  const VvGame g = ChapterSixGame();
  const VvPartitionOptions o = ChapterSixOptions();
  const VvPartitionResult& fresh = ChapterSix();
  const EndPointSet e = FindEndPoints(TerminalCvGame(g), o.band_nus, o.dispersal.end_points);
  const VvPartitionResult reused = ComputeVvPartition(g, o, {}, &fresh.dispersal, &e);
  ASSERT_EQ(reused.status, Status::kOk) << reused.message;
  ASSERT_EQ(reused.crossings.size(), fresh.crossings.size());
  for (std::size_t i = 0; i < fresh.crossings.size(); ++i) {
    EXPECT_DOUBLE_EQ(reused.crossings[i].p_ft, fresh.crossings[i].p_ft);
    EXPECT_DOUBLE_EQ(reused.crossings[i].relative_heading_rad, fresh.crossings[i].relative_heading_rad);
  }
  EXPECT_EQ(reused.trajectories_integrated, fresh.trajectories_integrated);
  EXPECT_EQ(reused.message, fresh.message);
}

// A second end-speed pair adds its own crossings; the game's pair gives the same ones as
// without a sweep. End speeds outside the model's validity are rejected.
TEST(VvPartitionTest, EndSpeedSweepAddsTheCrossingsOfEachPair) {
  const VvGame g = ChapterSixGame();
  const VvPartitionResult& single = ChapterSix();
  VvPartitionOptions o = ChapterSixOptions();
  o.end_speeds = {{g.pursuer_speed_tf_ft_s, g.evader_speed_tf_ft_s}, {800.0, 800.0}};
  const VvPartitionResult r = ComputeVvPartition(g, o, {}, &single.dispersal);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  std::size_t own = 0, other = 0;
  for (const VvCrossingPoint& c : r.crossings) {
    if (c.end_speeds.pursuer_ft_s == 850.0 && c.end_speeds.evader_ft_s == 780.0) {
      ASSERT_LT(own, single.crossings.size());
      EXPECT_DOUBLE_EQ(c.p_ft, single.crossings[own].p_ft);
      ++own;
    } else {
      EXPECT_EQ(c.end_speeds.pursuer_ft_s, 800.0);
      EXPECT_EQ(c.end_speeds.evader_ft_s, 800.0);
      ++other;
    }
  }
  EXPECT_EQ(own, single.crossings.size());
  EXPECT_GT(other, 0u);
  EXPECT_GT(r.trajectories_integrated, single.trajectories_integrated);

  o.end_speeds = {{2000.0, 780.0}};  // above Mach 0.9
  EXPECT_THROW(ComputeVvPartition(g, o, {}, &single.dispersal), std::invalid_argument);
}

TEST(VvPartitionTest, CancellationStopsTheRun) {
  CancellationToken token;
  token.RequestCancel();
  RunContext run;
  run.cancel = &token;
  const VvPartitionResult fresh = ComputeVvPartition(ChapterSixGame(), {}, run);
  EXPECT_EQ(fresh.status, Status::kCancelled);  // in the dispersal search
  const VvPartitionResult reused = ComputeVvPartition(ChapterSixGame(), {}, run, &ChapterSix().dispersal);
  EXPECT_EQ(reused.status, Status::kCancelled);  // in the band
  EXPECT_TRUE(reused.band.empty());
  EXPECT_LE(reused.trajectories_integrated, 2);  // the first ν's end points at most
}

}  // namespace
}  // namespace pkbarrier
