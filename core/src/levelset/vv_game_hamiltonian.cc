#include "pkbarrier/levelset/vv_game_hamiltonian.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pkbarrier/levelset/simd_clones.h"

namespace pkbarrier::levelset {
namespace {

// One player's control-law constants at a line's speed as plain doubles, for the vectorised
// bound pass (BoundArcHamiltonianLine): nothing to load through a pointer inside the loop.
struct PlayerLineConstants {
  double s;                               // −1 for P (minimiser), +1 for E (maximiser)
  double gravity, v, weight_lb;           // ft/s², ft/s, lb
  double drag_control_derivative_at_max;  // D_u(V, u_max), lb
  double max_turn_rate;                   // ω at u = +u_max: g u_max / V, rad/s (−u_max: its negative, exactly)
  double vdot_bound;                      // V̇ on |u| = u_max, ft/s²
  bool drag_convex;                       // VvPlayer::DragConvexInControl
};

// What a line of nodes at fixed speeds (V_p, V_e) shares: each player's control-law
// constants (VvPlayerAtSpeed), thrust and V̇ on the bound |u| = u_max.
struct SpeedConstants {
  SpeedConstants(const VvGame& game, double vp, double ve)
      : pursuer(game.pursuer, game.gravity_ft_s2, vp),
        evader(game.evader, game.gravity_ft_s2, ve),
        thrust_p(game.pursuer.Thrust(vp)),
        thrust_e(game.evader.Thrust(ve)),
        vdot_p_bound(SpeedRate(pursuer, thrust_p, game.pursuer.Drag(vp, pursuer.u_max))),
        vdot_e_bound(SpeedRate(evader, thrust_e, game.evader.Drag(ve, evader.u_max))) {}

  // V̇ = (g/W)(T − D).
  static double SpeedRate(const VvPlayerAtSpeed& at, double thrust, double drag) {
    return at.gravity / at.player->WeightLb() * (thrust - drag);
  }
  // V̇ at control u: the bound's value when |u| = u_max (D depends on u² only).
  static double SpeedRateAt(const VvPlayerAtSpeed& at, double thrust, double vdot_bound, double u) {
    return std::abs(u) == at.u_max ? vdot_bound : SpeedRate(at, thrust, at.player->Drag(at.v, u));
  }
  double TurnRateP(double u) const { return pursuer.gravity * u / pursuer.v; }
  double TurnRateE(double u) const { return evader.gravity * u / evader.v; }
  PlayerLineConstants PursuerLine() const { return LineConstants(pursuer, -1.0, TurnRateP(pursuer.u_max), vdot_p_bound); }
  PlayerLineConstants EvaderLine() const { return LineConstants(evader, 1.0, TurnRateE(evader.u_max), vdot_e_bound); }
  static PlayerLineConstants LineConstants(const VvPlayerAtSpeed& at, double s, double max_turn_rate,
                                           double vdot_bound) {
    return {s,          at.gravity,    at.v, at.player->WeightLb(), at.drag_control_derivative_at_max,
            max_turn_rate, vdot_bound, at.player->DragConvexInControl()};
  }

  VvPlayerAtSpeed pursuer, evader;
  double thrust_p, thrust_e, vdot_p_bound, vdot_e_bound;
};

// E's heading coefficient: the factor of ω_e in p · f.
inline double EvaderHeadingCostate(double x, double y, const double* p) {
  return p[kVvX] * y - p[kVvY] * x - p[kVvPsi];
}

// The rates the controls give: ω_p, ω_e (rad/s) and V̇_p, V̇_e (ft/s²).
struct ControlRates {
  double turn_p, turn_e, vdot_p, vdot_e;
};

// H = p_X (V_p cos ψ − V_e) + p_Y V_p sin ψ + p_ψ ω_p + λ_e ω_e + p_Vp V̇_p + p_Ve V̇_e given cos ψ = c,
// sin ψ = s; the (X, Y, ψ) part in the order of CvGameHamiltonian's formula, so that with
// V̇ ≡ 0 it rounds exactly as the CV game does (the reduction check).
inline double HamiltonianOfRates(double p_x, double p_y, double p_psi, double lambda_e, double p_vp, double p_ve,
                                 double vp, double ve, double c, double s, const ControlRates& r) {
  return p_x * (vp * c - ve) + p_y * vp * s + p_psi * r.turn_p + lambda_e * r.turn_e + p_vp * r.vdot_p +
         p_ve * r.vdot_e;
}

// H at one node given cos ψ, sin ψ, with the full control law (either arc).
inline double NodeHamiltonian(const SpeedConstants& k, double x, double y, double c, double s, const double* p) {
  const double lambda_e = EvaderHeadingCostate(x, y, p);
  const VvPlayerControl up = VvPlayerOptimalControl(k.pursuer, true, p[kVvPsi], p[kVvPursuerSpeed]);
  const VvPlayerControl ue = VvPlayerOptimalControl(k.evader, false, lambda_e, p[kVvEvaderSpeed]);
  const ControlRates rates{k.TurnRateP(up.u), k.TurnRateE(ue.u),
                           SpeedConstants::SpeedRateAt(k.pursuer, k.thrust_p, k.vdot_p_bound, up.u),
                           SpeedConstants::SpeedRateAt(k.evader, k.thrust_e, k.vdot_e_bound, ue.u)};
  return HamiltonianOfRates(p[kVvX], p[kVvY], p[kVvPsi], lambda_e, p[kVvPursuerSpeed], p[kVvEvaderSpeed],
                            k.pursuer.v, k.evader.v, c, s, rates);
}

// NodeHamiltonian for the n nodes of a ψ line (at (X, Y) = (x, y)) where both players fly a
// bound, vectorised: the margins and the arc choice of VvPlayerOptimalControl (VvControlMargins,
// VvChooseArc), ω = ±g u_max/V and V̇ on the bound are then the same operations on the same
// values, so h[k] is bit-identical to NodeHamiltonian's. Where either player's law picks the
// interior root (VvInteriorCubic::Root, scalar), interior[k] = 1 and h[k] is to be recomputed by
// NodeHamiltonian.
PKB_LEVELSET_SIMD_CLONES
void BoundArcHamiltonianLine(const PlayerLineConstants& pursuer, const PlayerLineConstants& evader, double x,
                             double y, int n, const double* __restrict p_vp, const double* __restrict p_ve,
                             const double* __restrict p_x, const double* __restrict p_y,
                             const double* __restrict p_psi, const double* __restrict cache,
                             double* __restrict h, unsigned char* __restrict interior) {
  // Scalars, not the structs, in the loop (GCC does not vectorise through their copies).
  const double sp = pursuer.s, gp = pursuer.gravity, vp = pursuer.v, wp = pursuer.weight_lb,
               dp = pursuer.drag_control_derivative_at_max, omega_p = pursuer.max_turn_rate;
  const double se = evader.s, ge = evader.gravity, ve = evader.v, we = evader.weight_lb,
               de = evader.drag_control_derivative_at_max, omega_e = evader.max_turn_rate;
  const double vdot_p = pursuer.vdot_bound, vdot_e = evader.vdot_bound;
  const bool convex_p = pursuer.drag_convex, convex_e = evader.drag_convex;
  for (int i = 0; i < n; ++i) {
    const double lambda_p = p_psi[i];
    const double lambda_e = p_x[i] * y - p_y[i] * x - p_psi[i];  // EvaderHeadingCostate
    const VvMarginPair mp = VvControlMargins(sp, lambda_p, p_vp[i], gp, vp, wp, dp);
    const VvMarginPair me = VvControlMargins(se, lambda_e, p_ve[i], ge, ve, we, de);
    const ControlRates rates{VvUpperBoundChosen(mp) ? omega_p : -omega_p, VvUpperBoundChosen(me) ? omega_e : -omega_e,
                             vdot_p, vdot_e};
    h[i] = HamiltonianOfRates(p_x[i], p_y[i], lambda_p, lambda_e, p_vp[i], p_ve[i], vp, ve, cache[2 * i],
                              cache[2 * i + 1], rates);
    interior[i] = static_cast<unsigned char>(VvInteriorChosen(mp, (sp * p_vp[i] > 0.0) & convex_p) |
                                             VvInteriorChosen(me, (se * p_ve[i] > 0.0) & convex_e));
  }
}

// H along a ψ line at (X, Y) = (px, py) and the speeds of k (EvaluateLine's contract).
void SpeedLine(const SpeedConstants& k, double px, double py, const double* last, int n, const double* const* p,
               const double* cache, double* h) {
  double node_p[5];
  if (cache == nullptr) {
    for (int i = 0; i < n; ++i) {
      for (int d = 0; d < 5; ++d) node_p[d] = p[d][i];
      h[i] = NodeHamiltonian(k, px, py, std::cos(last[i]), std::sin(last[i]), node_p);
    }
    return;
  }
  // The bound arcs vectorised, a chunk at a time; then the few interior-arc nodes one by one.
  constexpr int kChunk = 64;
  unsigned char interior[kChunk];
  const PlayerLineConstants pursuer = k.PursuerLine(), evader = k.EvaderLine();
  for (int begin = 0; begin < n; begin += kChunk) {
    const int m = std::min(kChunk, n - begin);
    BoundArcHamiltonianLine(pursuer, evader, px, py, m, p[kVvPursuerSpeed] + begin, p[kVvEvaderSpeed] + begin,
                            p[kVvX] + begin, p[kVvY] + begin, p[kVvPsi] + begin, cache + 2 * begin, h + begin,
                            interior);
    for (int j = 0; j < m; ++j) {
      if (!interior[j]) continue;
      const int i = begin + j;
      for (int d = 0; d < 5; ++d) node_p[d] = p[d][i];
      h[i] = NodeHamiltonian(k, px, py, cache[2 * i], cache[2 * i + 1], node_p);
    }
  }
}

}  // namespace

VvGameHamiltonian::VvGameHamiltonian(const VvGame& game) : game_(game) {
  std::string error;
  if (!game_.IsValid(&error)) throw std::invalid_argument("VvGameHamiltonian: " + error);
}

double VvGameHamiltonian::Evaluate(const double* x, const double* p) const {
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  return NodeHamiltonian(k, x[kVvX], x[kVvY], std::cos(x[kVvPsi]), std::sin(x[kVvPsi]), p);
}

void VvGameHamiltonian::FillNodeCache(const double* x, double* cache) const {
  cache[0] = std::cos(x[kVvPsi]);
  cache[1] = std::sin(x[kVvPsi]);
}

double VvGameHamiltonian::EvaluateCached(const double* x, const double* cache, const double* p) const {
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  return NodeHamiltonian(k, x[kVvX], x[kVvY], cache[0], cache[1], p);
}

void VvGameHamiltonian::EvaluateLine(const double* x, const double* last, int n, const double* const* p,
                                     const double* cache, double* h) const {
  SpeedLine(SpeedConstants(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]), x[kVvX], x[kVvY], last, n, p, cache, h);
}

void VvGameHamiltonian::EvaluateLines(const double* x, int dim, const double* coordinates, int rows,
                                      const double* last, int n, const double* const* p, const double* cache,
                                      std::size_t cache_stride, double* h) const {
  if (dim == kVvPursuerSpeed || dim == kVvEvaderSpeed) {
    Hamiltonian::EvaluateLines(x, dim, coordinates, rows, last, n, p, cache, cache_stride, h);
    return;
  }
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  ForEachLineOfLines(x, dim, coordinates, rows, n, p, cache, cache_stride, h,
                     [&](const double* line_x, const double* const* line_p, const double* line_cache, double* line_h) {
                       SpeedLine(k, line_x[kVvX], line_x[kVvY], last, n, line_p, line_cache, line_h);
                     });
}

void VvGameHamiltonian::PartialMaxMagnitudes(const double* x, const double* /*p_lo*/, const double* /*p_hi*/,
                                             double* alpha) const {
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  const double vp = k.pursuer.v, ve = k.evader.v;
  // D is monotone in |u|: V̇ over |u| ≤ u_max lies between its values at 0 and at the bound.
  const double vdot_p0 = SpeedConstants::SpeedRate(k.pursuer, k.thrust_p, game_.pursuer.Drag(vp, 0.0));
  const double vdot_e0 = SpeedConstants::SpeedRate(k.evader, k.thrust_e, game_.evader.Drag(ve, 0.0));
  const double wp = k.TurnRateP(k.pursuer.u_max), we = k.TurnRateE(k.evader.u_max);
  alpha[kVvPursuerSpeed] = std::max(std::abs(vdot_p0), std::abs(k.vdot_p_bound));
  alpha[kVvEvaderSpeed] = std::max(std::abs(vdot_e0), std::abs(k.vdot_e_bound));
  alpha[kVvX] = std::abs(vp * std::cos(x[kVvPsi]) - ve) + we * std::abs(x[kVvY]);
  alpha[kVvY] = vp * std::abs(std::sin(x[kVvPsi])) + we * std::abs(x[kVvX]);
  alpha[kVvPsi] = wp + we;
}

std::array<double, 5> VvGameHamiltonian::Dynamics(const double* x, double u_p, double u_e) const {
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  const double vp = k.pursuer.v, ve = k.evader.v;
  const double wp = k.TurnRateP(u_p), we = k.TurnRateE(u_e);
  std::array<double, 5> f{};
  f[kVvPursuerSpeed] = SpeedConstants::SpeedRate(k.pursuer, k.thrust_p, game_.pursuer.Drag(vp, u_p));
  f[kVvEvaderSpeed] = SpeedConstants::SpeedRate(k.evader, k.thrust_e, game_.evader.Drag(ve, u_e));
  f[kVvX] = vp * std::cos(x[kVvPsi]) - ve + we * x[kVvY];
  f[kVvY] = vp * std::sin(x[kVvPsi]) - we * x[kVvX];
  f[kVvPsi] = wp - we;
  return f;
}

void VvGameHamiltonian::OptimalControls(const double* x, const double* p, double* u_p, double* u_e) const {
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  *u_p = VvPlayerOptimalControl(k.pursuer, true, p[kVvPsi], p[kVvPursuerSpeed]).u;
  *u_e = VvPlayerOptimalControl(k.evader, false, EvaderHeadingCostate(x[kVvX], x[kVvY], p), p[kVvEvaderSpeed]).u;
}

}  // namespace pkbarrier::levelset
