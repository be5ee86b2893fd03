#include "pkbarrier/vv/backward.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pkbarrier/endpoints.h"
#include "test_util.h"
#include "vv_test_util.h"

namespace pkbarrier {
namespace {

// The VV and CV integrators take different steps (10 vs 6 components in the error
// norm), so over 60 s at rtol 1e-10 their results differ by the integration error:
// measured ≤ 4e-6 ft and 4e-9 in λ3, λ4 (chapter V end points). Tolerances ×25.
constexpr double kReductionPositionToleranceFt = 1e-4;
constexpr double kReductionHeadingToleranceRad = 1e-7;
constexpr double kReductionCostateTolerance = 1e-7;
constexpr double kReductionSwitchTimeToleranceS = 1e-7;
// |H| relative to its scale at t_f (≈ 1 for these end points): rtol 1e-10 gives ≲ 3e-10
// over the chapter VI trajectories; 1e-8 as in backward_test.cc.
constexpr double kHamiltonianTolerance = 1e-8;
// H_u / (|λ_ψ| g/V) on interior arcs: the Newton root is exact to round-off.
constexpr double kInteriorResidualTolerance = 1e-12;
// The rotation invariant is 0 at the end points and constant: integration error only.
constexpr double kRotationInvariantTolerance = 1e-10;
// At an arc event the margin that fired is zero to CVODE's root tolerance (relative to
// the margin's scale |λ_ψ| g/V, a turn-rate costate term).
constexpr double kEventMarginTolerance = 1e-8;

using testing::ZeroSpeedDynamicsGame;

VvTrajectory Integrate(const VvGame& g, const EndPoint& ep, const VvBackwardOptions& o) {
  VvBackwardIntegrator integrator;
  return integrator.Integrate(g, ToVvState(ep.x, g.pursuer_speed_tf_ft_s, g.evader_speed_tf_ft_s),
                              ToVvCostate(ep.lambda), ep.controls, o);
}

TEST(VvBackwardTest, WithoutThrustAndDragReproducesTheCvTrajectories) {
  const VvGame g = ZeroSpeedDynamicsGame();
  const CvGame cv = TerminalCvGame(g);
  int compared = 0, switches = 0;
  for (double nu : {-0.3, -0.05, 0.2}) {
    for (const EndPoint& ep : EndPointsForNu(cv, HalfPlane::kUpper, nu)) {
      VvBackwardOptions o;
      o.common.horizon_s = 60.0;
      const VvTrajectory vv = Integrate(g, ep, o);
      const Trajectory ref = BackwardIntegrator().Integrate(cv, ep.x, ep.lambda, ep.controls, o.common);
      ASSERT_EQ(vv.status, Status::kOk) << vv.message;
      ASSERT_EQ(vv.samples.size(), ref.samples.size());
      for (std::size_t i = 0; i < vv.samples.size(); ++i) {
        const VvTrajectoryPoint& a = vv.samples[i];
        const TrajectoryPoint& b = ref.samples[i];
        ASSERT_EQ(a.t_s, b.t_s);
        EXPECT_CLOSE(a.x[0], b.x[0], kReductionPositionToleranceFt);
        EXPECT_CLOSE(a.x[1], b.x[1], kReductionPositionToleranceFt);
        EXPECT_CLOSE(a.x[2], b.x[2], kReductionHeadingToleranceRad);
        EXPECT_CLOSE(a.x[3], b.x[3], kReductionHeadingToleranceRad);
        EXPECT_EQ(a.x[4], g.pursuer_speed_tf_ft_s);  // V̇ ≡ 0 exactly
        EXPECT_EQ(a.x[5], g.evader_speed_tf_ft_s);
        EXPECT_CLOSE(a.lambda[2], b.lambda[2], kReductionCostateTolerance);
        EXPECT_CLOSE(a.lambda[3], b.lambda[3], kReductionCostateTolerance);
        EXPECT_EQ(a.controls.pursuer, b.u_p);
        EXPECT_EQ(a.controls.evader, b.u_e);
      }
      // The same switches at the same times.
      std::vector<double> vv_switches, cv_switches;
      for (const auto& e : vv.events) {
        if (e.kind == EventKind::kPursuerSwitch || e.kind == EventKind::kEvaderSwitch) vv_switches.push_back(e.point.t_s);
        EXPECT_NE(e.kind, EventKind::kPursuerLeavesBound);  // no interior without drag
        EXPECT_NE(e.kind, EventKind::kEvaderLeavesBound);
      }
      for (const auto& e : ref.events) {
        if (e.kind == EventKind::kPursuerSwitch || e.kind == EventKind::kEvaderSwitch) cv_switches.push_back(e.point.t_s);
      }
      ASSERT_EQ(vv_switches.size(), cv_switches.size());
      switches += static_cast<int>(vv_switches.size());
      for (std::size_t i = 0; i < vv_switches.size(); ++i) {
        EXPECT_CLOSE(vv_switches[i], cv_switches[i], kReductionSwitchTimeToleranceS);
      }
      ++compared;
    }
  }
  EXPECT_GE(compared, 3);
  EXPECT_GE(switches, 1);  // the comparison covers a bang-bang switch
}

TEST(VvBackwardTest, ChapterSixTrajectoriesKeepHZeroAndHuZeroOnInteriorArcs) {
  const VvGame g = ChapterSixGame();
  const CvGame cv = TerminalCvGame(g);
  int interior_arcs = 0, bound_events = 0;
  for (double nu : {-0.3, -0.09, -0.05, 0.2}) {
    for (const EndPoint& ep : EndPointsForNu(cv, HalfPlane::kUpper, nu)) {
      VvBackwardOptions o;
      o.common.horizon_s = 60.0;
      const VvTrajectory tr = Integrate(g, ep, o);
      // Every such trajectory ends on the horizon or where a speed leaves the model.
      ASSERT_TRUE(tr.status == Status::kOk || tr.termination == Termination::kSpeedOutOfRange) << tr.message;
      EXPECT_LE(tr.max_abs_hamiltonian, kHamiltonianTolerance);
      EXPECT_LE(tr.max_interior_control_residual, kInteriorResidualTolerance);
      EXPECT_LE(tr.max_abs_rotation_invariant, kRotationInvariantTolerance);
      for (const VvTrajectoryPoint& pt : tr.samples) {
        if (pt.controls.pursuer_arc == VvControlArc::kInterior) {
          ++interior_arcs;
          // (6-6): H_uu > 0 for P (a minimum), and the control inside its moving bound.
          EXPECT_GT(VvHamiltonianControlCurvature(g, pt.x, pt.lambda, pt.controls.pursuer, pt.controls.evader).pursuer, 0.0);
          EXPECT_LE(std::abs(pt.controls.pursuer), g.pursuer.MaxTurnControl(pt.x[4]));
        }
        if (pt.controls.evader_arc == VvControlArc::kInterior) {
          EXPECT_LT(VvHamiltonianControlCurvature(g, pt.x, pt.lambda, pt.controls.pursuer, pt.controls.evader).evader, 0.0);
          EXPECT_LE(std::abs(pt.controls.evader), g.evader.MaxTurnControl(pt.x[5]));
        }
        // The arc followed is the pointwise saddle point (away from events).
        const VvControls best = VvOptimalControls(g, pt.x, pt.lambda);
        const VvSwitchingMargins m = VvMargins(g, pt.x, pt.lambda);
        const double scale = std::abs(pt.lambda[2]) * g.gravity_ft_s2 / pt.x[4] + 1e-12;
        if (std::min({std::abs(m.pursuer_upper), std::abs(m.pursuer_lower)}) > 1e-6 * scale) {
          EXPECT_EQ(best.pursuer_arc, pt.controls.pursuer_arc) << "t = " << pt.t_s;
        }
      }
      for (const VvTrajectoryEvent& e : tr.events) {
        if (e.kind != EventKind::kPursuerLeavesBound && e.kind != EventKind::kPursuerReachesBound) continue;
        ++bound_events;
        const VvSwitchingMargins m = VvMargins(g, e.point.x, e.point.lambda);
        const double scale = std::abs(e.point.lambda[2]) * g.gravity_ft_s2 / e.point.x[4];
        EXPECT_LE(std::min(std::abs(m.pursuer_upper), std::abs(m.pursuer_lower)), kEventMarginTolerance * scale);
      }
    }
  }
  EXPECT_GT(interior_arcs, 100);
  EXPECT_GT(bound_events, 2);
}

TEST(VvBackwardTest, MirrorEndPointsGiveMirrorTrajectories) {
  const VvGame g = ChapterSixGame();
  const EndPoint ep = EndPointsForNu(TerminalCvGame(g), HalfPlane::kUpper, -0.05).at(0);
  VvBackwardOptions o;
  o.common.horizon_s = 20.0;
  const VvState x = ToVvState(ep.x, 850.0, 780.0);
  const VvCostate l = ToVvCostate(ep.lambda);
  const VvTrajectory a = IntegrateVvBackward(g, x, l, o);
  const VvTrajectory b = IntegrateVvBackward(g, VvMirrorState(x), VvMirrorCostate(l), o);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const VvState xm = VvMirrorState(a.samples[i].x);
    for (int k = 0; k < 6; ++k) EXPECT_CLOSE(b.samples[i].x[k], xm[k], k < 2 || k >= 4 ? 1e-6 : 1e-10);
    EXPECT_CLOSE(b.samples[i].lambda[4], a.samples[i].lambda[4], 1e-12);
  }
}

TEST(VvBackwardTest, StopsWhereASpeedLeavesTheModel) {
  const VvGame g = ChapterSixGame();
  const EndPoint ep = EndPointsForNu(TerminalCvGame(g), HalfPlane::kUpper, 0.2).at(0);
  VvBackwardOptions o;
  o.common.horizon_s = 60.0;
  const VvTrajectory fast = Integrate(g, ep, o);
  // Backward from a 5 g turn the pursuer was faster: it reaches Mach 0.9 (933.2 ft/s).
  EXPECT_EQ(fast.status, Status::kOutOfDomain);
  EXPECT_EQ(fast.termination, Termination::kSpeedOutOfRange);
  EXPECT_NE(fast.message.find("pursuer"), std::string::npos) << fast.message;
  EXPECT_NE(fast.message.find("Mach"), std::string::npos) << fast.message;
  EXPECT_CLOSE(fast.final_point().x[4], g.pursuer.aircraft().MaxSpeed(), 1e-6);
  EXPECT_CLOSE(fast.final_point().pursuer_mach, 0.9, 1e-9);

  // The evader slows down backward along the ν = −0.05 trajectory (684 ft/s at 19 s).
  const EndPoint ep2 = EndPointsForNu(TerminalCvGame(g), HalfPlane::kUpper, -0.05).at(0);
  o.min_speed_ft_s = 720.0;
  const VvTrajectory slow = Integrate(g, ep2, o);
  EXPECT_EQ(slow.termination, Termination::kSpeedOutOfRange);
  EXPECT_NE(slow.message.find("evader"), std::string::npos) << slow.message;
  EXPECT_NE(slow.message.find("minimum speed"), std::string::npos) << slow.message;
  EXPECT_CLOSE(slow.final_point().x[5], 720.0, 1e-6);
}

TEST(VvBackwardTest, CornerSpeedCrossingsRestartTheIntegration) {
  const VvGame g = ChapterSixGame();
  const EndPoint ep = EndPointsForNu(TerminalCvGame(g), HalfPlane::kUpper, -0.05).at(0);
  VvBackwardOptions o;
  o.common.horizon_s = 20.0;
  const VvTrajectory tr = Integrate(g, ep, o);
  int corners = 0;
  for (const auto& e : tr.events) {
    if (e.kind == EventKind::kPursuerCornerSpeed) {
      ++corners;
      EXPECT_CLOSE(e.point.x[4], *g.pursuer.CornerSpeed(), 1e-6);
    }
  }
  EXPECT_GE(corners, 1);
}

TEST(VvBackwardTest, SingularArcsNeedAPursuerWithoutLiftDependentDrag) {
  const VvGame g = ChapterSixGame();
  const EndPoint ep = EndPointsForNu(TerminalCvGame(g), HalfPlane::kUpper, -0.05).at(0);
  VvBackwardOptions o;
  o.common.singular_arc = SingularArcPlan{-1.0, 1.0, +1};
  EXPECT_THROW(Integrate(g, ep, o), std::invalid_argument);
  o.common.singular_arc.reset();
  o.atol_speed_ft_s = 0.0;
  EXPECT_THROW(Integrate(g, ep, o), std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier
