#include "pkbarrier/levelset/hamiltonian.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "pkbarrier/levelset/numerical_hamiltonian.h"
#include "test_util.h"

namespace pkbarrier::levelset {
namespace {

// H is a closed form of the same sums the brute force evaluates: rounding only.
constexpr double kRoundoffTolerance = 1e-12;

// min over P's turn rate, max over E's, of p·f, on a grid of controls that contains the
// bang-bang extremes (p·f is affine in each control, so the extremes are optimal).
template <typename F>
double BruteForceMinMax(double wp_max, double we_max, F&& p_dot_f) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = -4; i <= 4; ++i) {
    double worst = -std::numeric_limits<double>::infinity();
    for (int j = -4; j <= 4; ++j) worst = std::max(worst, p_dot_f(wp_max * i / 4.0, we_max * j / 4.0));
    best = std::min(best, worst);
  }
  return best;
}

TEST(CvGameHamiltonianTest, MatchesBruteForceMinMaxOfTheSpecDynamics) {
  CvGameParameters q;
  q.pursuer_speed = 7.0;
  q.evader_speed = 4.0;
  q.pursuer_max_turn = 0.6;
  q.evader_max_turn = 1.3;
  const CvGameHamiltonian h(q);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double x[3] = {u(rng), u(rng), u(rng)}, p[3] = {u(rng), u(rng), u(rng)};
    // SPEC §6: Ẋ = Vp cos ψ − Ve + ω_e Y, Ẏ = Vp sin ψ − ω_e X, ψ̇ = ω_p − ω_e.
    auto pf = [&](double wp, double we) {
      return p[0] * (q.pursuer_speed * std::cos(x[2]) - q.evader_speed + we * x[1]) +
             p[1] * (q.pursuer_speed * std::sin(x[2]) - we * x[0]) + p[2] * (wp - we);
    };
    EXPECT_CLOSE(h.Evaluate(x, p), BruteForceMinMax(q.pursuer_max_turn, q.evader_max_turn, pf), kRoundoffTolerance);
    // The optimal controls attain H.
    double wp = 0.0, we = 0.0;
    h.OptimalControls(x, p, &wp, &we);
    EXPECT_CLOSE(pf(wp, we), h.Evaluate(x, p), kRoundoffTolerance);
    const std::array<double, 3> f = h.Dynamics(x, wp, we);
    EXPECT_CLOSE(p[0] * f[0] + p[1] * f[1] + p[2] * f[2], h.Evaluate(x, p), kRoundoffTolerance);
    // α_i bounds |f_i| for every admissible control pair.
    double alpha[3];
    h.PartialMaxMagnitudes(x, p, p, alpha);
    for (double a : {-1.0, 1.0}) {
      for (double b : {-1.0, 1.0}) {
        const std::array<double, 3> g = h.Dynamics(x, a * q.pursuer_max_turn, b * q.evader_max_turn);
        for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(g[static_cast<std::size_t>(i)]), alpha[i] + 1e-12);
      }
    }
  }
}

// air3D (Merz; ToolboxLS air3D.m): ẋ = −v_a + v_b cos ψ + a y, ẏ = v_b sin ψ − a x, ψ̇ = b − a,
// a (evader) maximises, b (pursuer) minimises: the CV game with X ↔ x, Vp ↔ v_b, Ve ↔ v_a,
// ω_e ↔ a, ω_p ↔ b. Distinct parameters so a swapped mapping would fail.
TEST(CvGameHamiltonianTest, Air3dMappingMatchesMerzCoordinates) {
  Air3dParameters m;
  m.v_a = 3.0;
  m.v_b = 5.0;
  m.a_max = 0.7;
  m.b_max = 1.2;
  const CvGameHamiltonian h = CvGameHamiltonian::FromAir3d(m);
  EXPECT_EQ(h.parameters().pursuer_speed, 5.0);
  EXPECT_EQ(h.parameters().evader_speed, 3.0);
  EXPECT_EQ(h.parameters().pursuer_max_turn, 1.2);
  EXPECT_EQ(h.parameters().evader_max_turn, 0.7);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double x[3] = {u(rng), u(rng), u(rng)}, p[3] = {u(rng), u(rng), u(rng)};
    auto merz = [&](double b, double a) {
      return p[0] * (-m.v_a + m.v_b * std::cos(x[2]) + a * x[1]) + p[1] * (m.v_b * std::sin(x[2]) - a * x[0]) +
             p[2] * (b - a);
    };
    EXPECT_CLOSE(h.Evaluate(x, p), BruteForceMinMax(m.b_max, m.a_max, merz), kRoundoffTolerance);
    const double a = 0.3, b = -0.9;
    const std::array<double, 3> f = h.Dynamics(x, b, a);
    EXPECT_CLOSE(f[0], -m.v_a + m.v_b * std::cos(x[2]) + a * x[1], kRoundoffTolerance);
    EXPECT_CLOSE(f[1], m.v_b * std::sin(x[2]) - a * x[0], kRoundoffTolerance);
    EXPECT_CLOSE(f[2], b - a, kRoundoffTolerance);
  }
}

// EvaluateLine (the solver's batched path) equals EvaluateCached node by node, bit for bit;
// with a null cache it falls back to Evaluate. The default implementation (Isotropic)
// equals Evaluate.
TEST(CvGameHamiltonianTest, EvaluateLineEqualsEvaluateCachedBitForBit) {
  const CvGameHamiltonian h = CvGameHamiltonian::FromAir3d(Air3dParameters{});
  EXPECT_TRUE(h.NodeCacheDependsOnLastCoordinateOnly());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  constexpr int kNodes = 13;
  std::vector<double> psi(kNodes), cache(2 * kNodes), p0(kNodes), p1(kNodes), p2(kNodes), line(kNodes);
  const double x[3] = {u(rng), u(rng), 123.0};  // x[2] is ignored
  for (int k = 0; k < kNodes; ++k) {
    psi[k] = u(rng);
    p0[k] = u(rng);
    p1[k] = u(rng);
    p2[k] = u(rng);
    const double node[3] = {x[0], x[1], psi[k]};
    h.FillNodeCache(node, cache.data() + 2 * k);
  }
  const double* p[3] = {p0.data(), p1.data(), p2.data()};
  h.EvaluateLine(x, psi.data(), kNodes, p, cache.data(), line.data());
  for (int k = 0; k < kNodes; ++k) {
    const double node[3] = {x[0], x[1], psi[k]}, gradient[3] = {p0[k], p1[k], p2[k]};
    EXPECT_EQ(line[k], h.EvaluateCached(node, cache.data() + 2 * k, gradient)) << k;
  }
  h.EvaluateLine(x, psi.data(), kNodes, p, nullptr, line.data());
  for (int k = 0; k < kNodes; ++k) {
    const double node[3] = {x[0], x[1], psi[k]}, gradient[3] = {p0[k], p1[k], p2[k]};
    EXPECT_EQ(line[k], h.Evaluate(node, gradient)) << k;
  }
  const IsotropicHamiltonian iso(3, 2.0);
  iso.EvaluateLine(x, psi.data(), kNodes, p, nullptr, line.data());
  for (int k = 0; k < kNodes; ++k) {
    const double node[3] = {x[0], x[1], psi[k]}, gradient[3] = {p0[k], p1[k], p2[k]};
    EXPECT_EQ(line[k], iso.Evaluate(node, gradient)) << k;
  }
}

TEST(CvGameHamiltonianTest, BadParametersThrow) {
  CvGameParameters q;
  q.evader_max_turn = -1.0;
  EXPECT_THROW(CvGameHamiltonian{q}, std::invalid_argument);
  q = CvGameParameters{};
  q.pursuer_speed = 0.0;
  EXPECT_THROW(CvGameHamiltonian{q}, std::invalid_argument);
}

TEST(IsotropicHamiltonianTest, MinusSpeedTimesGradientNorm) {
  const IsotropicHamiltonian h(2, 1.5);
  const double x[2] = {0.0, 0.0}, p[2] = {3.0, -4.0};
  EXPECT_CLOSE(h.Evaluate(x, p), -7.5, kRoundoffTolerance);
  double alpha[2];
  h.PartialMaxMagnitudes(x, p, p, alpha);
  EXPECT_EQ(alpha[0], 1.5);
  EXPECT_EQ(alpha[1], 1.5);
  EXPECT_THROW(IsotropicHamiltonian(0, 1.0), std::invalid_argument);
  EXPECT_THROW(IsotropicHamiltonian(1, -1.0), std::invalid_argument);
}

// Ĥ = H((D⁺+D⁻)/2) − Σ α (D⁺ − D⁻)/2, and sign −1 negates H but not the dissipation.
TEST(LaxFriedrichsTest, FluxFormula) {
  const IsotropicHamiltonian h(2, 1.0);
  const double x[2] = {0.0, 0.0}, dm[2] = {1.0, 2.0}, dp[2] = {5.0, 4.0}, alpha[2] = {2.0, 0.5};
  const double avg_norm = std::hypot(3.0, 3.0);
  const double diss = 2.0 * (5.0 - 1.0) / 2.0 + 0.5 * (4.0 - 2.0) / 2.0;
  EXPECT_CLOSE(LaxFriedrichs(h, x, dm, dp, alpha), -avg_norm - diss, kRoundoffTolerance);
  EXPECT_CLOSE(LaxFriedrichs(h, x, dm, dp, alpha, -1.0), avg_norm - diss, kRoundoffTolerance);
  for (Dissipation d : {Dissipation::kGlobal, Dissipation::kLocal}) {
    Dissipation back = Dissipation::kGlobal;
    ASSERT_TRUE(StringToDissipation(DissipationToString(d), &back));
    EXPECT_EQ(back, d);
  }
  Dissipation d = Dissipation::kLocal;
  EXPECT_FALSE(StringToDissipation("roe", &d));
  EXPECT_EQ(d, Dissipation::kLocal);
}

}  // namespace
}  // namespace pkbarrier::levelset
