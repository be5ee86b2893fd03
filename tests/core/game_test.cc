#include "pkbarrier/game.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier {
namespace {

// Central differences, step 1e-4 in x and λ-scaled steps: truncation ≲ 1e-7 of the scale.
constexpr double kFiniteDifferenceTolerance = 1e-7;

struct Sample {
  State x;
  Costate lambda;
};

std::vector<Sample> RandomSamples(int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(-8000.0, 2000.0), ang(-M_PI, M_PI), lam(-1e-3, 1e-3),
      lam_h(-5.0, 5.0);
  std::vector<Sample> s;
  for (int i = 0; i < n; ++i) {
    s.push_back({State(pos(rng), pos(rng), ang(rng), ang(rng)),
                 Costate(lam(rng), lam(rng), lam_h(rng), lam_h(rng))});
  }
  return s;
}

TEST(GameTest, ChapterFiveGameParameters) {
  const CvGame g = ChapterFiveGame();
  std::string error;
  EXPECT_TRUE(g.IsValid(&error)) << error;
  EXPECT_CLOSE(g.PursuerMaxTurnRate(), 0.18544, 1e-4);
  EXPECT_CLOSE(g.EvaderMaxTurnRate(), 0.17989, 1e-4);
  EXPECT_CLOSE(g.target.Pk(), 5.0 / 9.0, 1e-15);
}

TEST(GameTest, InvalidGamesNameTheField) {
  CvGame g = ChapterFiveGame();
  std::string error;
  g.pursuer_speed_ft_s = -850.0;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("pursuer_speed_ft_s"), std::string::npos);
  g = ChapterFiveGame();
  g.target.semi_minor_ft = 3000.0;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("semi_minor_ft"), std::string::npos);
  g = ChapterFiveGame();
  g.evader_u_max = NAN;
  EXPECT_FALSE(g.IsValid(&error));
}

// H_λ = f and λ̇ = −H_x (3-8): the costate equations (5-2) against finite differences.
TEST(GameTest, CostateEquationsAreMinusHamiltonianGradient) {
  const CvGame g = ChapterFiveGame();
  for (const Sample& s : RandomSamples(40)) {
    for (double up : {-g.pursuer_u_max, 0.0, g.pursuer_u_max}) {
      for (double ue : {-g.evader_u_max, g.evader_u_max}) {
        const Costate rate = CvCostateRate(g, s.x, s.lambda);
        for (int i = 0; i < 4; ++i) {
          const double h = 1e-4;
          State xp = s.x, xm = s.x;
          xp[i] += h;
          xm[i] -= h;
          const double dh_dx = (CvHamiltonian(g, xp, s.lambda, up, ue) - CvHamiltonian(g, xm, s.lambda, up, ue)) / (2 * h);
          const double scale = std::max(1e-6, std::abs(dh_dx));
          EXPECT_CLOSE(rate[i], -dh_dx, kFiniteDifferenceTolerance * scale + 1e-12);
          // H is linear in λ: ∂H/∂λ_i = f_i exactly.
          Costate lp = s.lambda;
          lp[i] += 1.0;
          EXPECT_CLOSE(CvHamiltonian(g, s.x, lp, up, ue) - CvHamiltonian(g, s.x, s.lambda, up, ue),
                       CvDynamics(g, s.x, up, ue)[i], 1e-9 * std::max(1.0, std::abs(CvDynamics(g, s.x, up, ue)[i])));
        }
      }
    }
  }
}

// (5-5, 5-6): u_p* minimises and u_e* maximises H over the admissible controls.
TEST(GameTest, OptimalControlsAreASaddlePoint) {
  const CvGame g = ChapterFiveGame();
  for (const Sample& s : RandomSamples(40)) {
    const Controls u = CvOptimalControls(g, s.lambda);
    const double h_star = CvHamiltonian(g, s.x, s.lambda, u.pursuer, u.evader);
    EXPECT_CLOSE(h_star, CvOptimalHamiltonian(g, s.x, s.lambda), 1e-12);
    for (int k = -10; k <= 10; ++k) {
      const double up = g.pursuer_u_max * k / 10.0, ue = g.evader_u_max * k / 10.0;
      EXPECT_LE(h_star, CvHamiltonian(g, s.x, s.lambda, up, u.evader) + 1e-12);
      EXPECT_GE(h_star, CvHamiltonian(g, s.x, s.lambda, u.pursuer, ue) - 1e-12);
    }
  }
}

// The dynamics commute with the mirror about the p axis, with the controls' signs flipped.
TEST(GameTest, MirrorSymmetryOfDynamicsAndCostates) {
  const CvGame g = ChapterFiveGame();
  for (const Sample& s : RandomSamples(20)) {
    const State f = CvDynamics(g, s.x, 2.0, 3.0);
    const State fm = CvDynamics(g, MirrorState(s.x), -2.0, -3.0);
    EXPECT_TRUE(fm.isApprox(MirrorState(f), 1e-12));
    const Costate r = CvCostateRate(g, s.x, s.lambda);
    const Costate rm = CvCostateRate(g, MirrorState(s.x), MirrorCostate(s.lambda));
    EXPECT_TRUE((rm - MirrorCostate(r)).norm() <= 1e-12 * (1.0 + r.norm()));
    EXPECT_CLOSE(CvOptimalHamiltonian(g, MirrorState(s.x), MirrorCostate(s.lambda)),
                 CvOptimalHamiltonian(g, s.x, s.lambda), 1e-12);
  }
}

// d/dt (λ2 x1 − λ1 x2 + λ3 + λ4) = 0 along the combined state–costate flow, any controls.
TEST(GameTest, RotationInvariantIsConserved) {
  const CvGame g = ChapterFiveGame();
  for (const Sample& s : RandomSamples(20)) {
    const State f = CvDynamics(g, s.x, 1.5, -2.0);
    const Costate r = CvCostateRate(g, s.x, s.lambda);
    const double rate = r[1] * s.x[0] + s.lambda[1] * f[0] - r[0] * s.x[1] - s.lambda[0] * f[1] + r[2] + r[3];
    EXPECT_CLOSE(rate, 0.0, 1e-12);
  }
}

TEST(GameTest, EBodyCostateIsTheJacobianTranspose) {
  for (const Sample& s : RandomSamples(10)) {
    const EBodyCostate e = ToEBodyCostate(s.x, s.lambda);
    // Perturb p along E's heading: Δx = (cos x4, sin x4, 0, 0) ⇒ ΔJ = λ·Δx = λ_p.
    EXPECT_CLOSE(e.lambda_p, s.lambda[0] * std::cos(s.x[3]) + s.lambda[1] * std::sin(s.x[3]), 1e-15);
    EXPECT_CLOSE(e.lambda_q, -s.lambda[0] * std::sin(s.x[3]) + s.lambda[1] * std::cos(s.x[3]), 1e-15);
    EXPECT_CLOSE(std::hypot(e.lambda_p, e.lambda_q), std::hypot(s.lambda[0], s.lambda[1]), 1e-15);
  }
}

TEST(GameTest, WrapAngle) {
  EXPECT_CLOSE(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_CLOSE(WrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_CLOSE(WrapAngle(0.5 - 4 * M_PI), 0.5, 1e-12);
}

}  // namespace
}  // namespace pkbarrier
