#include "pkbarrier/backward.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pkbarrier/endpoints.h"
#include "pkbarrier/root_finding.h"
#include "test_util.h"

namespace pkbarrier {
namespace {

// |H| along a trajectory relative to the scale of its terms at t_f
// (|λ1|V_p + |λ2|V_p + |λ3|ω_p + |λ4|ω_e ≈ 1): rtol 1e-10 gives ~1e-10; 1e-8 leaves margin
// for the error growth over 60 s and the switches.
constexpr double kHamiltonianTolerance = 1e-8;
// The requirement for switch times on a closed-form bang-bang problem.
constexpr double kSwitchTimeTolerance = 1e-8;

double HamiltonianScale(const CvGame& g, const Costate& l) {
  return (std::abs(l[0]) + std::abs(l[1])) * g.pursuer_speed_ft_s + std::abs(l[2]) * g.PursuerMaxTurnRate() +
         std::abs(l[3]) * g.EvaderMaxTurnRate();
}

// Closed-form solution of one arc of the CV game (x3, x4 linear in t), from (x0, λ0) at
// t0 over t − t0. Integrals of (5-1), (5-2).
struct ArcSolution {
  const CvGame* game;
  State x0;
  Costate l0;
  double wp, we;  // ẋ3, ẋ4 on this arc

  State X(double dt) const {
    const double vp = game->pursuer_speed_ft_s, ve = game->evader_speed_ft_s;
    const double a = x0[2], b = x0[3], a1 = a + wp * dt, b1 = b + we * dt;
    return {x0[0] + vp / wp * (std::sin(a1) - std::sin(a)) - ve / we * (std::sin(b1) - std::sin(b)),
            x0[1] - vp / wp * (std::cos(a1) - std::cos(a)) + ve / we * (std::cos(b1) - std::cos(b)), a1, b1};
  }
  Costate L(double dt) const {
    const double vp = game->pursuer_speed_ft_s, ve = game->evader_speed_ft_s;
    const double a = x0[2], b = x0[3], a1 = a + wp * dt, b1 = b + we * dt;
    return {l0[0], l0[1],
            l0[2] + vp / wp * (l0[0] * (std::cos(a) - std::cos(a1)) - l0[1] * (std::sin(a1) - std::sin(a))),
            l0[3] + ve / we * (l0[0] * (std::cos(b1) - std::cos(b)) + l0[1] * (std::sin(b1) - std::sin(b)))};
  }
  // The first zero of λ3 backward (dt < 0) within [−horizon, 0).
  double FirstLambda3Zero(double horizon) const {
    std::vector<double> grid;
    for (int i = 0; i <= 20000; ++i) grid.push_back(-horizon * (1.0 - i / 20000.0));
    grid.back() = -1e-9;
    const auto roots = AllRootsOnGrid([&](double dt) { return L(dt)[2]; }, grid, 1e-15);
    return roots.empty() ? NAN : roots.back().x;  // the latest root before t0 = the first met
  }
};

TEST(BackwardTest, SwitchTimesMatchTheClosedForm) {
  const CvGame g = ChapterFiveGame();
  // A bang-bang problem: λ4 large so E never switches; λ3 grazes up through zero within 2 s.
  const State x0(-5500.0, 3000.0, -0.6, 0.0);
  const Costate l0(-4e-4, 4e-4, -0.03, 50.0);
  const Controls u0 = TerminalControls(g, x0, l0);
  ASSERT_GT(u0.pursuer, 0.0);
  BackwardOptions o;
  o.horizon_s = 60.0;
  o.sample_spacing_s = 0.5;
  // rtol 1e-12: at the default 1e-10 the third switch (t ≈ −33 s, where λ̇3 is small)
  // moves by 3e-8 s, which is integration error of λ3 (≈ 1e-10 × |λ3|max / |λ̇3|), not
  // the switching mechanism; the mechanism is what 1e-8 s checks here.
  o.rtol = 1e-12;
  o.atol_position_ft = 1e-10;
  o.atol_heading_rad = 1e-14;
  o.atol_costate = 1e-18;
  const Trajectory tr = IntegrateBackward(g, x0, l0, o);
  ASSERT_EQ(tr.status, Status::kOk) << tr.message;

  // The closed-form switch times, arc by arc: each arc flips P's turn.
  std::vector<double> expected;
  ArcSolution arc{&g, x0, l0, g.PursuerMaxTurnRate(), g.EvaderMaxTurnRate()};
  double t_arc = 0.0;
  while (true) {
    const double dt = arc.FirstLambda3Zero(o.horizon_s + t_arc);
    if (!std::isfinite(dt)) break;
    t_arc += dt;
    expected.push_back(t_arc);
    arc = ArcSolution{&g, arc.X(dt), arc.L(dt), -arc.wp, arc.we};
  }
  const ArcSolution arc1{&g, x0, l0, g.PursuerMaxTurnRate(), g.EvaderMaxTurnRate()};
  std::vector<double> switches;
  for (const TrajectoryEvent& e : tr.events) {
    if (e.kind == EventKind::kPursuerSwitch) switches.push_back(e.point.t_s);
    EXPECT_NE(e.kind, EventKind::kEvaderSwitch);
  }
  ASSERT_GE(expected.size(), 2u);
  ASSERT_EQ(switches.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_CLOSE(switches[i], expected[i], kSwitchTimeTolerance);
  const double t1 = expected[0];
  // Dense samples on the first arc agree with the closed form (positions to 1e-5 ft).
  for (const TrajectoryPoint& s : tr.samples) {
    if (s.t_s < t1) break;
    EXPECT_TRUE((s.x - arc1.X(s.t_s)).head<2>().norm() < 1e-5) << "t = " << s.t_s;
    EXPECT_CLOSE(s.lambda[2], arc1.L(s.t_s)[2], 1e-10);
  }
}

std::vector<EndPoint> SomeEndPoints(const CvGame& g) {
  std::vector<EndPoint> eps;
  for (double nu : {-1.0, -0.3, -0.05, 0.0, 0.2}) {
    for (HalfPlane h : {HalfPlane::kUpper, HalfPlane::kLower}) {
      for (const EndPoint& ep : EndPointsForNu(g, h, nu)) eps.push_back(ep);
    }
  }
  return eps;
}

TEST(BackwardTest, HamiltonianVanishesAlongOptimalTrajectories) {
  const CvGame g = ChapterFiveGame();
  BackwardIntegrator integrator;
  BackwardOptions o;
  o.horizon_s = 60.0;
  int switches = 0;
  for (const EndPoint& ep : SomeEndPoints(g)) {
    const Trajectory tr = integrator.Integrate(g, ep.x, ep.lambda, ep.controls, o);
    ASSERT_EQ(tr.status, Status::kOk) << tr.message;
    EXPECT_EQ(tr.termination, Termination::kHorizon);
    EXPECT_LE(tr.max_abs_hamiltonian, kHamiltonianTolerance * HamiltonianScale(g, ep.lambda));
    EXPECT_LE(tr.max_abs_rotation_invariant, 1e-8);
    for (const TrajectoryEvent& e : tr.events) switches += e.kind == EventKind::kPursuerSwitch || e.kind == EventKind::kEvaderSwitch;
  }
  EXPECT_GT(switches, 5);  // the check covers trajectories with switches
}

TEST(BackwardTest, MirrorEndPointsGiveMirrorTrajectories) {
  const CvGame g = ChapterFiveGame();
  BackwardOptions o;
  o.horizon_s = 40.0;
  o.sample_spacing_s = 0.25;
  for (double nu : {-0.3, 0.2}) {
    const EndPoint up = EndPointsForNu(g, HalfPlane::kUpper, nu).at(0);
    const EndPoint lo = EndPointsForNu(g, HalfPlane::kLower, -nu).at(0);
    const Trajectory a = IntegrateBackward(g, up.x, up.lambda, o);
    const Trajectory b = IntegrateBackward(g, lo.x, lo.lambda, o);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      EXPECT_DOUBLE_EQ(a.samples[i].t_s, b.samples[i].t_s);
      EXPECT_TRUE((MirrorState(a.samples[i].x) - b.samples[i].x).head<2>().norm() < 1e-6);
      EXPECT_CLOSE(a.samples[i].q_ft, -b.samples[i].q_ft, 1e-6);
      EXPECT_CLOSE(a.samples[i].relative_heading_rad, -b.samples[i].relative_heading_rad, 1e-9);
    }
  }
}

// Tightening rtol 100× moves the final state by less than 1e-5 ft (positions ~1e4 ft:
// 1e-9 relative) and the switch times by less than 1e-8 s.
TEST(BackwardTest, ConvergesWhenTolerancesTighten) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.3).at(0);
  BackwardOptions coarse, fine;
  coarse.horizon_s = fine.horizon_s = 60.0;
  fine.rtol = coarse.rtol / 100.0;
  fine.atol_position_ft = coarse.atol_position_ft / 100.0;
  fine.atol_heading_rad = coarse.atol_heading_rad / 100.0;
  fine.atol_costate = coarse.atol_costate / 100.0;
  const Trajectory a = IntegrateBackward(g, ep.x, ep.lambda, coarse);
  const Trajectory b = IntegrateBackward(g, ep.x, ep.lambda, fine);
  EXPECT_TRUE((a.final_point().x - b.final_point().x).head<2>().norm() < 1e-5);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) EXPECT_CLOSE(a.events[i].point.t_s, b.events[i].point.t_s, 1e-8);
}

TEST(BackwardTest, StopsAtTheKthQCrossing) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  BackwardOptions o;
  o.stop_at_q_crossing = 2;
  const Trajectory tr = IntegrateBackward(g, ep.x, ep.lambda, o);
  EXPECT_EQ(tr.termination, Termination::kQCrossing);
  ASSERT_NE(tr.QCrossing(2), nullptr);
  EXPECT_EQ(tr.QCrossing(3), nullptr);
  EXPECT_CLOSE(tr.final_point().q_ft, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(tr.final_point().t_s, tr.QCrossing(2)->point.t_s);
}

TEST(BackwardTest, StopsWhenLeavingTheBox) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  BackwardOptions o;
  o.box = PqBox{-3000.0, 3000.0, -5000.0, 5000.0};
  const Trajectory tr = IntegrateBackward(g, ep.x, ep.lambda, o);
  EXPECT_EQ(tr.termination, Termination::kLeftBox);
  EXPECT_EQ(tr.status, Status::kOutOfDomain);  // no answer outside the domain, said plainly
  EXPECT_NE(tr.message.find("domain box"), std::string::npos);
  const TrajectoryPoint& f = tr.final_point();
  const double edge = std::min({f.p_ft + 3000.0, 3000.0 - f.p_ft, f.q_ft + 5000.0, 5000.0 - f.q_ft});
  EXPECT_CLOSE(edge, 0.0, 1e-6);
  EXPECT_GT(f.t_s, -60.0);
}

TEST(BackwardTest, DenseSamplesAtTheRequestedSpacing) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  BackwardOptions o;
  o.horizon_s = 10.0;
  o.sample_spacing_s = 0.5;
  const Trajectory tr = IntegrateBackward(g, ep.x, ep.lambda, o);
  ASSERT_EQ(tr.samples.size(), 21u);  // t = 0, −0.5, …, −10
  for (std::size_t i = 0; i < tr.samples.size(); ++i) EXPECT_CLOSE(tr.samples[i].t_s, -0.5 * static_cast<double>(i), 1e-12);
}

TEST(BackwardTest, StepLimitIsAStatusNotAHang) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  BackwardOptions o;
  o.max_steps = 10;
  const Trajectory tr = IntegrateBackward(g, ep.x, ep.lambda, o);
  EXPECT_EQ(tr.status, Status::kSolverFailure);
  EXPECT_NE(tr.message.find("max_steps"), std::string::npos);
  EXPECT_FALSE(tr.samples.empty());
}

TEST(BackwardTest, CancellationStopsTheIntegration) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  CancellationToken token;
  token.RequestCancel();
  RunContext run;
  run.cancel = &token;
  const Trajectory tr = IntegrateBackward(g, ep.x, ep.lambda, BackwardOptions{}, run);
  EXPECT_EQ(tr.status, Status::kCancelled);
  EXPECT_EQ(tr.termination, Termination::kCancelled);
}

// The step allowance (run_context.h) is shared by every integration of a computation: the
// steps one takes are gone for the next, and the integration that meets the end of it
// stops as cancelled, its context then Cancelled() for whatever follows.
TEST(BackwardTest, AStepAllowanceIsSharedByTheIntegrationsThatDrawOnIt) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  BackwardOptions o;
  o.horizon_s = 20.0;
  const Trajectory free_run = IntegrateBackward(g, ep.x, ep.lambda, o);
  ASSERT_EQ(free_run.status, Status::kOk);
  ASSERT_GT(free_run.steps, 20);
  // Enough for one integration and half of a second.
  StepAllowance allowance(static_cast<double>(free_run.steps) * 1.5);
  RunContext run;
  run.steps = &allowance;
  const Trajectory first = IntegrateBackward(g, ep.x, ep.lambda, o, run);
  EXPECT_EQ(first.status, Status::kOk);
  EXPECT_EQ(first.steps, free_run.steps);
  EXPECT_FALSE(run.Cancelled());
  const Trajectory second = IntegrateBackward(g, ep.x, ep.lambda, o, run);
  EXPECT_EQ(second.status, Status::kCancelled);
  EXPECT_EQ(second.termination, Termination::kCancelled);
  EXPECT_NE(second.message.find("step allowance"), std::string::npos) << second.message;
  EXPECT_LT(second.steps, free_run.steps);
  EXPECT_TRUE(allowance.Spent());
  EXPECT_TRUE(run.Cancelled());
  EXPECT_TRUE(run.Within(0.0, 0.5).Cancelled());
  EXPECT_TRUE(run.WithoutProgress().Cancelled());
  // No allowance, or an unlimited one, changes nothing.
  StepAllowance unlimited(std::numeric_limits<double>::infinity());
  run.steps = &unlimited;
  EXPECT_EQ(IntegrateBackward(g, ep.x, ep.lambda, o, run).steps, free_run.steps);
  EXPECT_FALSE(unlimited.Spent());
}

TEST(BackwardTest, RejectsInvalidArguments) {
  const CvGame g = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(g, HalfPlane::kUpper, -0.1).at(0);
  BackwardOptions o;
  o.rtol = -1.0;
  EXPECT_THROW(IntegrateBackward(g, ep.x, ep.lambda, o), std::invalid_argument);
  o = BackwardOptions{};
  o.horizon_s = NAN;
  EXPECT_THROW(IntegrateBackward(g, ep.x, ep.lambda, o), std::invalid_argument);
  State bad = ep.x;
  bad[0] = INFINITY;
  EXPECT_THROW(IntegrateBackward(g, bad, ep.lambda, BackwardOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier
