#include "pkbarrier/vv/game.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "test_util.h"
#include "vv_test_util.h"

namespace pkbarrier {
namespace {

// Central differences with step h have truncation error ~h² f'''/6 and round-off
// ~ε|f|/h. With |x| ≲ 1e4 ft, 1e3 ft/s and relative steps 1e-6 both are ≲ 1e-8 of the
// scale of H's terms: checked relative to that scale.
constexpr double kFiniteDifferenceTolerance = 1e-7;
// H_u at the interior root, relative to |λ_ψ| g / V: the Newton
// root is exact to a few ulps of the cubic's terms.
constexpr double kInteriorResidualTolerance = 1e-12;
// The brute-force optimum over a grid of 20,001 controls on [−u_max, u_max] is within
// half a grid step (≈ 2.5e-4) of the true one; H differs by ≲ H_uu step²: compare H.
constexpr double kBruteForceHamiltonianTolerance = 1e-9;
// Exact identities evaluated in different order: a few ulps of the terms.
constexpr double kRoundOff = 1e-13;

using testing::ZeroSpeedDynamicsGame;

// Scale of H's terms at (x, λ): Σ |λ_i f_i| with each player on its upper bound.
double HamiltonianScale(const VvGame& g, const VvState& x, const VvCostate& l) {
  const VvState f = VvDynamics(g, x, g.pursuer.MaxTurnControl(x[4]), g.evader.MaxTurnControl(x[5]));
  return l.cwiseAbs().dot(f.cwiseAbs()) + std::abs(l[0] * x[4]) + std::abs(l[1] * x[5]);
}

struct Sample {
  VvState x;
  VvCostate l;
};

// Random states in the model's domain and costates of the sizes met on trajectories
// (λ1, λ2 ~ 5e-4 /ft, λ3, λ4 ~ 1e-2, λ5, λ6 ~ 1e-3 s/ft). Fixed seed.
std::vector<Sample> RandomSamples(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-8000.0, 8000.0), ang(-M_PI, M_PI), vp(500.0, 920.0),
      ve(500.0, 920.0), l12(-1e-3, 1e-3), l34(-3e-2, 3e-2), l56(-3e-3, 3e-3);
  std::vector<Sample> out;
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.x << pos(rng), pos(rng), ang(rng), ang(rng), vp(rng), ve(rng);
    s.l << l12(rng), l12(rng), l34(rng), l34(rng), l56(rng), l56(rng);
    out.push_back(s);
  }
  return out;
}

TEST(VvGameTest, ChapterSixPlayersMatchSpecCheckValues) {
  const VvGame g = ChapterSixGame();
  // SPEC §1: u_max(850) = 4.8990 (5 g), u_max(780) = 4.3610 (lift-limited).
  EXPECT_CLOSE(g.pursuer.MaxTurnControl(850.0), 4.8990, 1e-4);
  EXPECT_CLOSE(g.evader.MaxTurnControl(780.0), 4.3610, 1e-4);
  // Corner speed where n_lift = 5: (5 − 0.16)/0.00814 + 250 ft/s.
  ASSERT_TRUE(g.pursuer.CornerSpeed().has_value());
  EXPECT_CLOSE(*g.pursuer.CornerSpeed(), 250.0 + 4.84 / 0.00814, 1e-9);
  EXPECT_EQ(g.pursuer.MaxTurnControlSlope(850.0), 0.0);  // above the corner: 5 g
  std::string error;
  EXPECT_TRUE(g.IsValid(&error)) << error;
  EXPECT_TRUE(g.pursuer.HasSpeedDynamics());
  EXPECT_FALSE(ZeroSpeedDynamicsGame().pursuer.HasSpeedDynamics());
}

TEST(VvGameTest, SpeedRateAndDragDerivativesMatchAircraftModelAndFiniteDifferences) {
  const VvGame g = ChapterSixGame();
  const VvPlayer& p = g.pursuer;
  for (double v : {500.0, 780.0, 850.0, 920.0}) {
    for (double u : {0.0, 1.3, -3.7}) {
      VvState x;
      x << 0, 0, 0, 0, v, v;
      // The game's ẋ5 is the aircraft's V̇ at standard gravity.
      EXPECT_CLOSE(VvDynamics(g, x, u, u)[4], p.aircraft().SpeedRate(v, u), kRoundOff * 100.0);
      const double hv = 1e-6 * v, hu = 1e-6;
      const double scale = p.Drag(v, u);
      EXPECT_CLOSE((p.Drag(v + hv, u) - p.Drag(v - hv, u)) / (2 * hv) * v / scale,
                   p.DragSpeedDerivative(v, u) * v / scale, kFiniteDifferenceTolerance);
      EXPECT_CLOSE((p.Drag(v, u + hu) - p.Drag(v, u - hu)) / (2 * hu) / scale,
                   p.DragControlDerivative(v, u) / scale, kFiniteDifferenceTolerance);
      EXPECT_CLOSE((p.DragControlDerivative(v, u + hu) - p.DragControlDerivative(v, u - hu)) / (2 * hu) / scale,
                   p.DragControlSecondDerivative(v, u) / scale, kFiniteDifferenceTolerance);
    }
  }
  // du_max/dV below the corner (lift-limited) against a central difference.
  const double v = 700.0, h = 1e-3;
  EXPECT_CLOSE(g.evader.MaxTurnControlSlope(v),
               (g.evader.MaxTurnControl(v + h) - g.evader.MaxTurnControl(v - h)) / (2 * h), 1e-9);
}

TEST(VvGameTest, InteriorControlSolvesTheCubicOverManyDecades) {
  const VvPlayer& p = ChapterSixGame().pursuer;
  const double a4 = p.aircraft().A4(), a5 = p.aircraft().A5(), w = p.WeightLb();
  for (double v : {400.0, 850.0}) {
    for (double ratio : {-1e3, -2.0, -1e-3, -1e-9, 1e-12, 1e-6, 0.5, 7.0, 1e4}) {
      // ratio = λ_ψ/λ_V; the root of 4A5 u³ + (4A5 + 2A4 V⁴) u − ratio W V⁵ = 0.
      const double u = p.InteriorControl(v, ratio, 1.0);
      const double a = 4 * a5, b = a + 2 * a4 * std::pow(v, 4), c = ratio * w * std::pow(v, 5);
      const double residual = a * u * u * u + b * u - c;
      EXPECT_LE(std::abs(residual), 1e-14 * (std::abs(a * u * u * u) + std::abs(b * u) + std::abs(c)))
          << "v " << v << " ratio " << ratio << " u " << u;
      EXPECT_EQ(u > 0.0, c > 0.0);
    }
  }
}

// The previous closed form of the interior root (hyperbolic Cardano polished by one Newton
// step): u = 2k sinh(asinh(r/(2k³))/3), k = √(p/3), for u³ + p u = r.
double HyperbolicCardanoRoot(double p, double r) {
  const double k = std::sqrt(p / 3.0);
  double u = 2.0 * k * std::sinh(std::asinh(r / (2.0 * k * k * k)) / 3.0);
  u -= (u * u * u + p * u - r) / (3.0 * u * u + p);
  return u;
}

// The Newton root agrees with the closed form it replaced to a few ulps, over random speeds
// and costate ratios λ_ψ/λ_V spanning the linear (|u| ≪ √p) and cubic regimes.
TEST(VvGameTest, InteriorControlAgreesWithTheHyperbolicCardanoRoot) {
  const VvPlayer& p = ChapterSixGame().pursuer;
  const double a4 = p.aircraft().A4(), a5 = p.aircraft().A5(), w = p.WeightLb();
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> speed(p.aircraft().MinSpeed() + 1.0, p.aircraft().MaxSpeed());
  std::uniform_real_distribution<double> decade(-12.0, 6.0);
  double max_relative = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double v = speed(rng), ratio = (i % 2 ? 1.0 : -1.0) * std::pow(10.0, decade(rng));
    const double a = 4 * a5, b = a + 2 * a4 * v * v * v * v, c = ratio * w * v * v * v * v * v;
    const double old_u = HyperbolicCardanoRoot(b / a, c / a), u = p.InteriorControl(v, ratio, 1.0);
    max_relative = std::max(max_relative, std::abs(u - old_u) / std::abs(old_u));
  }
  RecordProperty("max_relative_difference", std::to_string(max_relative));
  std::printf("max |u_newton − u_cardano| / |u_cardano| = %.3g\n", max_relative);
  EXPECT_LE(max_relative, 1e-15);  // both within ~2 ulp of the true root
}

TEST(VvGameTest, OptimalControlsAreTheSaddlePointOfH) {
  const VvGame g = ChapterSixGame();
  int interior_p = 0, interior_e = 0, bound_p = 0, bound_e = 0;
  for (const Sample& s : RandomSamples(400, 7)) {
    const VvControls u = VvOptimalControls(g, s.x, s.l);
    const double mp = g.pursuer.MaxTurnControl(s.x[4]), me = g.evader.MaxTurnControl(s.x[5]);
    // Brute force: min over u_p of H (P), max over u_e (E); H separates in u_p, u_e.
    double best_p = INFINITY, best_e = -INFINITY;
    for (int k = 0; k <= 20000; ++k) {
      const double t = -1.0 + 2.0 * k / 20000.0;
      best_p = std::min(best_p, VvHamiltonian(g, s.x, s.l, t * mp, u.evader));
      best_e = std::max(best_e, VvHamiltonian(g, s.x, s.l, u.pursuer, t * me));
    }
    const double h = VvHamiltonian(g, s.x, s.l, u.pursuer, u.evader);
    const double scale = HamiltonianScale(g, s.x, s.l);
    EXPECT_LE(h - best_p, kBruteForceHamiltonianTolerance * scale);
    EXPECT_GE(h - best_e, -kBruteForceHamiltonianTolerance * scale);
    EXPECT_LE(std::abs(u.pursuer), mp * (1 + kRoundOff));
    EXPECT_LE(std::abs(u.evader), me * (1 + kRoundOff));
    const Controls hu = VvHamiltonianControlGradient(g, s.x, s.l, u.pursuer, u.evader);
    const Controls huu = VvHamiltonianControlCurvature(g, s.x, s.l, u.pursuer, u.evader);
    if (u.pursuer_arc == VvControlArc::kInterior) {
      ++interior_p;
      EXPECT_LE(std::abs(hu.pursuer), kInteriorResidualTolerance * std::abs(s.l[2]) * g.gravity_ft_s2 / s.x[4]);
      EXPECT_GT(huu.pursuer, 0.0);  // (6-6): a minimum for P
    } else {
      ++bound_p;
    }
    if (u.evader_arc == VvControlArc::kInterior) {
      ++interior_e;
      EXPECT_LE(std::abs(hu.evader), kInteriorResidualTolerance * std::abs(s.l[3]) * g.gravity_ft_s2 / s.x[5]);
      EXPECT_LT(huu.evader, 0.0);  // (6-6): a maximum for E
    } else {
      ++bound_e;
    }
  }
  // The samples exercise both kinds of arc for both players.
  EXPECT_GT(interior_p, 20);
  EXPECT_GT(interior_e, 20);
  EXPECT_GT(bound_p, 20);
  EXPECT_GT(bound_e, 20);
}

// λ̇ = −∂H*/∂x against central differences of the saddle value H*(x, λ), at samples
// where no arc changes within the difference stencil.
TEST(VvGameTest, CostateRatesAreMinusTheGradientOfTheSaddleHamiltonian) {
  for (const VvGame& g : {ChapterSixGame(), ZeroSpeedDynamicsGame()}) {
    int checked = 0, on_lift_limited_bound = 0;
    for (const Sample& s : RandomSamples(300, 11)) {
      const VvControls u = VvOptimalControls(g, s.x, s.l);
      const VvCostate rate = VvCostateRate(g, s.x, s.l, u);
      const VvCostate fixed = VvCostateRateFixedControls(g, s.x, s.l, u.pursuer, u.evader);
      const double scale = HamiltonianScale(g, s.x, s.l);
      VvCostate fd, fd_fixed;
      bool same_arcs = true;
      for (int i = 0; i < 6; ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(s.x[i]));
        VvState xp = s.x, xm = s.x;
        xp[i] += h;
        xm[i] -= h;
        const VvControls up = VvOptimalControls(g, xp, s.l), um = VvOptimalControls(g, xm, s.l);
        same_arcs = same_arcs && up.pursuer_arc == u.pursuer_arc && um.pursuer_arc == u.pursuer_arc &&
                    up.evader_arc == u.evader_arc && um.evader_arc == u.evader_arc;
        fd[i] = -(VvHamiltonian(g, xp, s.l, up.pursuer, up.evader) -
                  VvHamiltonian(g, xm, s.l, um.pursuer, um.evader)) / (2 * h);
        fd_fixed[i] = -(VvHamiltonian(g, xp, s.l, u.pursuer, u.evader) -
                        VvHamiltonian(g, xm, s.l, u.pursuer, u.evader)) / (2 * h);
      }
      // Near the corner speed the stencil straddles the kink of u_max(V).
      const auto near_corner = [](const VvPlayer& p, double v) {
        return p.CornerSpeed() && std::abs(v - *p.CornerSpeed()) < 1e-2;
      };
      if (!same_arcs || near_corner(g.pursuer, s.x[4]) || near_corner(g.evader, s.x[5])) continue;
      ++checked;
      if ((u.evader_arc != VvControlArc::kInterior && g.evader.MaxTurnControlSlope(s.x[5]) > 0.0) ||
          (u.pursuer_arc != VvControlArc::kInterior && g.pursuer.MaxTurnControlSlope(s.x[4]) > 0.0)) {
        ++on_lift_limited_bound;
      }
      for (int i = 0; i < 6; ++i) {
        // Costate i has the units of H / x_i: scale the error by a typical |x_i|.
        const double xs = i < 2 ? 1e4 : (i < 4 ? 1.0 : 1e3);
        EXPECT_CLOSE(rate[i] * xs / scale, fd[i] * xs / scale, kFiniteDifferenceTolerance) << "component " << i;
        EXPECT_CLOSE(fixed[i] * xs / scale, fd_fixed[i] * xs / scale, kFiniteDifferenceTolerance)
            << "component " << i;
      }
    }
    EXPECT_GT(checked, 200);
    EXPECT_GT(on_lift_limited_bound, 50);  // the u_max'(V) term is exercised
  }
}

TEST(VvGameTest, WithoutThrustAndDragTheGameIsTheCvGame) {
  const VvGame g = ZeroSpeedDynamicsGame();
  for (const Sample& s : RandomSamples(200, 3)) {
    CvGame cv = TerminalCvGame(g);
    cv.pursuer_speed_ft_s = s.x[4];
    cv.evader_speed_ft_s = s.x[5];
    cv.pursuer_u_max = g.pursuer.MaxTurnControl(s.x[4]);
    cv.evader_u_max = g.evader.MaxTurnControl(s.x[5]);
    const State x4 = s.x.head<4>();
    const Costate l4 = s.l.head<4>();
    const VvControls u = VvOptimalControls(g, s.x, s.l);
    const Controls ucv = CvOptimalControls(cv, l4);
    EXPECT_EQ(u.pursuer, ucv.pursuer);
    EXPECT_EQ(u.evader, ucv.evader);
    const VvState f = VvDynamics(g, s.x, u.pursuer, u.evader);
    EXPECT_TRUE(f.head<4>().isApprox(CvDynamics(cv, x4, ucv.pursuer, ucv.evader), kRoundOff));
    EXPECT_EQ(f[4], 0.0);
    EXPECT_EQ(f[5], 0.0);
    const VvCostate r = VvCostateRate(g, s.x, s.l, u);
    EXPECT_TRUE(r.head<4>().isApprox(CvCostateRate(cv, x4, l4), kRoundOff));
    EXPECT_CLOSE(VvOptimalHamiltonian(g, s.x, s.l), CvOptimalHamiltonian(cv, x4, l4),
                 kRoundOff * HamiltonianScale(g, s.x, s.l));
  }
}

TEST(VvGameTest, MirrorSymmetry) {
  const VvGame g = ChapterSixGame();
  for (const Sample& s : RandomSamples(100, 5)) {
    const VvState xm = VvMirrorState(s.x);
    const VvCostate lm = VvMirrorCostate(s.l);
    const VvControls u = VvOptimalControls(g, s.x, s.l), um = VvOptimalControls(g, xm, lm);
    const double scale = HamiltonianScale(g, s.x, s.l);
    EXPECT_CLOSE(um.pursuer, -u.pursuer, kRoundOff * 10);
    EXPECT_CLOSE(um.evader, -u.evader, kRoundOff * 10);
    EXPECT_CLOSE(VvOptimalHamiltonian(g, xm, lm), VvOptimalHamiltonian(g, s.x, s.l), kRoundOff * scale);
    const VvCostate r = VvCostateRate(g, s.x, s.l, u), rm = VvCostateRate(g, xm, lm, um);
    EXPECT_TRUE(rm.isApprox(VvMirrorCostate(r), 1e-12));
  }
}

TEST(VvGameTest, EndPointLiftsHaveZeroSpeedCostates) {
  const State x(-7000.0, 100.0, 0.2, 0.0);
  const Costate l(1e-3, 2e-4, -3e-2, 4e-3);
  const VvState y = ToVvState(x, 850.0, 780.0);
  const VvCostate m = ToVvCostate(l);
  EXPECT_EQ(y[4], 850.0);
  EXPECT_EQ(y[5], 780.0);
  EXPECT_EQ(m[4], 0.0);
  EXPECT_EQ(m[5], 0.0);
  EXPECT_EQ(VvRotationInvariant(y, m), CvRotationInvariant(x, l));
}

}  // namespace
}  // namespace pkbarrier
