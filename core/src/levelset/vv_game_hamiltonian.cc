#include "pkbarrier/levelset/vv_game_hamiltonian.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pkbarrier::levelset {
namespace {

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

  VvPlayerAtSpeed pursuer, evader;
  double thrust_p, thrust_e, vdot_p_bound, vdot_e_bound;
};

// E's heading coefficient: the factor of ω_e in p · f.
inline double EvaderHeadingCostate(double x, double y, const double* p) {
  return p[kVvX] * y - p[kVvY] * x - p[kVvPsi];
}

// H at one node given cos ψ, sin ψ; the (X, Y, ψ) part in the order of CvGameHamiltonian's
// formula, so that with V̇ ≡ 0 it rounds exactly as the CV game does (the reduction check).
inline double NodeHamiltonian(const SpeedConstants& k, double x, double y, double c, double s, const double* p) {
  const double lambda_e = EvaderHeadingCostate(x, y, p);
  const VvPlayerControl up = VvPlayerOptimalControl(k.pursuer, true, p[kVvPsi], p[kVvPursuerSpeed]);
  const VvPlayerControl ue = VvPlayerOptimalControl(k.evader, false, lambda_e, p[kVvEvaderSpeed]);
  const double vp = k.pursuer.v, ve = k.evader.v;
  const double vdot_p = SpeedConstants::SpeedRateAt(k.pursuer, k.thrust_p, k.vdot_p_bound, up.u);
  const double vdot_e = SpeedConstants::SpeedRateAt(k.evader, k.thrust_e, k.vdot_e_bound, ue.u);
  return p[kVvX] * (vp * c - ve) + p[kVvY] * vp * s + p[kVvPsi] * k.TurnRateP(up.u) + lambda_e * k.TurnRateE(ue.u) +
         p[kVvPursuerSpeed] * vdot_p + p[kVvEvaderSpeed] * vdot_e;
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
  const SpeedConstants k(game_, x[kVvPursuerSpeed], x[kVvEvaderSpeed]);
  const double px = x[kVvX], py = x[kVvY];
  double node_p[5];
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 5; ++d) node_p[d] = p[d][i];
    const double c = cache != nullptr ? cache[2 * i] : std::cos(last[i]);
    const double s = cache != nullptr ? cache[2 * i + 1] : std::sin(last[i]);
    h[i] = NodeHamiltonian(k, px, py, c, s, node_p);
  }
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
