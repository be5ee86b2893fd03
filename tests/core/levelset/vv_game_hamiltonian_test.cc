// VvGameHamiltonian (levelset/vv_game_hamiltonian.h) against brute force over the controls:
// its dissipation bounds are never exceeded, its H is the min–max of ∇V·f over a fine
// control grid (both κ signs: interior and bound optima), its line/cached forms equal
// Evaluate, and with V̇ ≡ 0 it is CvGameHamiltonian bit for bit.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "../vv_test_util.h"
#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "pkbarrier/levelset/vv_game_hamiltonian.h"
#include "pkbarrier/vv/game.h"

namespace pkbarrier::levelset {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Sample {
  double x[5];
  double p[5];
};

// Random states in the speed box and the CV (X, Y) box, and gradients with the scales of a
// value in ft: p_X, p_Y ~ 1, p_ψ ~ 10³ ft/rad, p_V ~ 10 ft/(ft/s); any signs (κ ≤ 0 and > 0).
std::vector<Sample> RandomSamples(const VvGame& game, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), sym(-1.0, 1.0);
  const double vp_lo = game.pursuer.aircraft().MinSpeed(), vp_hi = game.pursuer.aircraft().MaxSpeed();
  const double ve_lo = game.evader.aircraft().MinSpeed(), ve_hi = game.evader.aircraft().MaxSpeed();
  std::vector<Sample> out;
  for (int i = 0; i < n; ++i) {
    Sample s{};
    s.x[kVvPursuerSpeed] = vp_lo + (vp_hi - vp_lo) * u01(rng);
    s.x[kVvEvaderSpeed] = ve_lo + (ve_hi - ve_lo) * u01(rng);
    s.x[kVvX] = -9000.0 + 8000.0 * u01(rng);
    s.x[kVvY] = 6000.0 * sym(rng);
    s.x[kVvPsi] = kPi * sym(rng);
    s.p[kVvX] = sym(rng);
    s.p[kVvY] = sym(rng);
    s.p[kVvPsi] = 1000.0 * sym(rng);
    s.p[kVvPursuerSpeed] = 10.0 * sym(rng);
    s.p[kVvEvaderSpeed] = 10.0 * sym(rng);
    if (i % 5 == 0) s.p[kVvPursuerSpeed] = 0.0;  // κ = 0: the CV law
    out.push_back(s);
  }
  return out;
}

double Dot(const std::array<double, 5>& f, const double* p) {
  double h = 0.0;
  for (int d = 0; d < 5; ++d) h += f[static_cast<std::size_t>(d)] * p[d];
  return h;
}

TEST(VvGameHamiltonianTest, DissipationBoundsHoldOverAllControls) {
  const VvGame game = ChapterSixGame();
  const VvGameHamiltonian h(game);
  constexpr int kN = 41;
  for (const Sample& s : RandomSamples(game, 40, 1)) {
    double alpha[5];
    h.PartialMaxMagnitudes(s.x, s.p, s.p, alpha);
    const double mp = game.pursuer.MaxTurnControl(s.x[0]), me = game.evader.MaxTurnControl(s.x[1]);
    double worst[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) {
        const std::array<double, 5> f = h.Dynamics(s.x, mp * (2.0 * i / (kN - 1) - 1.0), me * (2.0 * j / (kN - 1) - 1.0));
        for (int d = 0; d < 5; ++d) worst[d] = std::max(worst[d], std::abs(f[static_cast<std::size_t>(d)]));
      }
    }
    for (int d = 0; d < 5; ++d) {
      EXPECT_LE(worst[d], alpha[d] * (1.0 + 1e-12)) << "dimension " << d;
      // The bound is attained (by a bound or u = 0 control, both on the grid): not loose.
      EXPECT_GE(worst[d], alpha[d] * (1.0 - 1e-12)) << "dimension " << d;
    }
  }
}

// min over u_p of max over u_e of ∇V·f on an (n × n) control grid, nested (no use of the
// separability the closed form relies on).
double BruteForceNested(const VvGameHamiltonian& h, const VvGame& game, const Sample& s, int n) {
  const double mp = game.pursuer.MaxTurnControl(s.x[0]), me = game.evader.MaxTurnControl(s.x[1]);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    double worst = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      const double up = mp * (2.0 * i / (n - 1) - 1.0), ue = me * (2.0 * j / (n - 1) - 1.0);
      worst = std::max(worst, Dot(h.Dynamics(s.x, up, ue), s.p));
    }
    best = std::min(best, worst);
  }
  return best;
}

// The same, separably: min over u_p (u_e = 0) + max over u_e (u_p = 0) − the u-free part,
// on a finer 1-D grid.
double BruteForceSeparable(const VvGameHamiltonian& h, const VvGame& game, const Sample& s, int n) {
  const double mp = game.pursuer.MaxTurnControl(s.x[0]), me = game.evader.MaxTurnControl(s.x[1]);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * i / (n - 1) - 1.0;
    lo = std::min(lo, Dot(h.Dynamics(s.x, mp * t, 0.0), s.p));
    hi = std::max(hi, Dot(h.Dynamics(s.x, 0.0, me * t), s.p));
  }
  return lo + hi - Dot(h.Dynamics(s.x, 0.0, 0.0), s.p);
}

TEST(VvGameHamiltonianTest, EvaluateIsTheMinMaxOverAFineControlGrid) {
  const VvGame game = ChapterSixGame();
  const VvGameHamiltonian h(game);
  int interior = 0, bound = 0;
  double worst_nested = 0.0, worst_separable = 0.0;
  for (const Sample& s : RandomSamples(game, 60, 2)) {
    const double value = h.Evaluate(s.x, s.p);
    // Scale: |∇V|·|f| summed, the size of the terms that cancel.
    double alpha[5];
    h.PartialMaxMagnitudes(s.x, s.p, s.p, alpha);
    double scale = 0.0;
    for (int d = 0; d < 5; ++d) scale += std::abs(s.p[d]) * alpha[d];
    const double nested = BruteForceNested(h, game, s, 201);
    const double separable = BruteForceSeparable(h, game, s, 20001);
    worst_nested = std::max(worst_nested, std::abs(nested - value) / scale);
    worst_separable = std::max(worst_separable, std::abs(separable - value) / scale);
    // Named tolerances: the grid's error in an interior optimum is O(Δu²) (Δu = 2u_max/(n−1)).
    EXPECT_NEAR(nested, value, 1e-4 * scale);
    EXPECT_NEAR(separable, value, 1e-8 * scale);
    double u_p = 0.0, u_e = 0.0;
    h.OptimalControls(s.x, s.p, &u_p, &u_e);
    EXPECT_NEAR(Dot(h.Dynamics(s.x, u_p, u_e), s.p), value, 1e-12 * scale);
    const bool interior_p = std::abs(u_p) < game.pursuer.MaxTurnControl(s.x[0]);
    ++(interior_p ? interior : bound);
  }
  // Both arcs were exercised.
  EXPECT_GT(interior, 5);
  EXPECT_GT(bound, 5);
  std::printf("max |H - brute force| / scale: nested 201x201 %.2e, separable 20001 %.2e\n", worst_nested,
              worst_separable);
}

TEST(VvGameHamiltonianTest, LineAndCachedFormsEqualEvaluate) {
  const VvGame game = ChapterSixGame();
  const VvGameHamiltonian h(game);
  const std::vector<Sample> samples = RandomSamples(game, 16, 3);
  const double x[5] = {800.0, 760.0, -4000.0, 1500.0, 0.0};
  std::vector<double> last, cache, out(samples.size());
  std::vector<double> pd[5];
  for (const Sample& s : samples) {
    last.push_back(s.x[kVvPsi]);
    double c[2];
    double node[5] = {x[0], x[1], x[2], x[3], s.x[kVvPsi]};
    h.FillNodeCache(node, c);
    cache.push_back(c[0]);
    cache.push_back(c[1]);
    for (int d = 0; d < 5; ++d) pd[d].push_back(s.p[d]);
  }
  const double* p[5] = {pd[0].data(), pd[1].data(), pd[2].data(), pd[3].data(), pd[4].data()};
  h.EvaluateLine(x, last.data(), static_cast<int>(samples.size()), p, cache.data(), out.data());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double node[5] = {x[0], x[1], x[2], x[3], last[k]};
    EXPECT_EQ(out[k], h.Evaluate(node, samples[k].p));
    EXPECT_EQ(out[k], h.EvaluateCached(node, &cache[2 * k], samples[k].p));
  }
  // Several lines at once (EvaluateLines, the solver's block of rows) equal EvaluateLine line by
  // line, along Y (the speeds' constants shared) and along a speed (the default), bit for bit.
  const int n = static_cast<int>(samples.size());
  for (int dim : {kVvY, kVvX, kVvPursuerSpeed}) {
    const double coordinates[3] = {x[dim] - 10.0, x[dim], x[dim] + 25.0};
    std::vector<double> lines_p[5], lines_out(3 * samples.size()), line_out(samples.size());
    for (int d = 0; d < 5; ++d) {
      for (int r = 0; r < 3; ++r) {
        for (double v : pd[d]) lines_p[d].push_back(v * (1.0 + 0.5 * r) - 0.1 * r);
      }
    }
    const double* lp[5] = {lines_p[0].data(), lines_p[1].data(), lines_p[2].data(), lines_p[3].data(),
                           lines_p[4].data()};
    h.EvaluateLines(x, dim, coordinates, 3, last.data(), n, lp, cache.data(), 0, lines_out.data());
    for (int r = 0; r < 3; ++r) {
      double xr[5] = {x[0], x[1], x[2], x[3], x[4]};
      xr[dim] = coordinates[r];
      const double* rp[5];
      for (int d = 0; d < 5; ++d) rp[d] = lp[d] + r * n;
      h.EvaluateLine(xr, last.data(), n, rp, cache.data(), line_out.data());
      EXPECT_EQ(std::memcmp(line_out.data(), lines_out.data() + r * n, samples.size() * sizeof(double)), 0)
          << "dim " << dim << " line " << r;
    }
  }
}

TEST(VvGameHamiltonianTest, WithoutSpeedDynamicsIsTheCvHamiltonianBitForBit) {
  const VvGame game = testing::ZeroSpeedDynamicsGame();
  const VvGameHamiltonian h(game);
  for (const Sample& s : RandomSamples(game, 50, 4)) {
    CvGame cv = TerminalCvGame(game);
    cv.pursuer_speed_ft_s = s.x[kVvPursuerSpeed];
    cv.evader_speed_ft_s = s.x[kVvEvaderSpeed];
    cv.pursuer_u_max = game.pursuer.MaxTurnControl(cv.pursuer_speed_ft_s);
    cv.evader_u_max = game.evader.MaxTurnControl(cv.evader_speed_ft_s);
    const CvGameHamiltonian h3(capture::LevelSetGame(cv));
    const double x3[3] = {s.x[kVvX], s.x[kVvY], s.x[kVvPsi]}, p3[3] = {s.p[kVvX], s.p[kVvY], s.p[kVvPsi]};
    EXPECT_EQ(h.Evaluate(s.x, s.p), h3.Evaluate(x3, p3));
    double alpha5[5], alpha3[3];
    h.PartialMaxMagnitudes(s.x, s.p, s.p, alpha5);
    h3.PartialMaxMagnitudes(x3, p3, p3, alpha3);
    EXPECT_EQ(alpha5[kVvPursuerSpeed], 0.0);
    EXPECT_EQ(alpha5[kVvEvaderSpeed], 0.0);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(alpha5[kVvX + d], alpha3[d]);
  }
}

TEST(VvGameHamiltonianTest, ControlsAreVvOptimalControlsOfTheMappedCostate) {
  // One law: at x3 = ψ, x4 = 0 the earth-frame costate (λ3, λ4, λ5, λ6) = (p_ψ, p_X Y − p_Y X
  // − p_ψ, p_Vp, p_Ve) gives VvOptimalControls the same controls.
  const VvGame game = ChapterSixGame();
  const VvGameHamiltonian h(game);
  for (const Sample& s : RandomSamples(game, 30, 5)) {
    VvState x;
    x << 0.0, 0.0, s.x[kVvPsi], 0.0, s.x[kVvPursuerSpeed], s.x[kVvEvaderSpeed];
    VvCostate l;
    l << 0.0, 0.0, s.p[kVvPsi], s.p[kVvX] * s.x[kVvY] - s.p[kVvY] * s.x[kVvX] - s.p[kVvPsi], s.p[kVvPursuerSpeed],
        s.p[kVvEvaderSpeed];
    const VvControls u = VvOptimalControls(game, x, l);
    double u_p = 0.0, u_e = 0.0;
    h.OptimalControls(s.x, s.p, &u_p, &u_e);
    EXPECT_EQ(u_p, u.pursuer);
    EXPECT_EQ(u_e, u.evader);
  }
}

TEST(VvGameHamiltonianTest, RejectsAnInvalidGame) {
  VvGame game = ChapterSixGame();
  game.pursuer_speed_tf_ft_s = -1.0;
  EXPECT_THROW(VvGameHamiltonian{game}, std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier::levelset
