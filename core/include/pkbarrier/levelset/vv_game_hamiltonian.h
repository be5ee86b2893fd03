// The variable-velocity (VV) pursuit–evasion game in E-body coordinates for the level-set
// solver (SPEC §6; thesis ch. VI; vv/game.h): the 5-D state, in the grid's order,
//   x = (V_p, V_e, X, Y, ψ)      (ft/s, ft/s, ft, ft, rad)
// so that every speed pair (V_p, V_e) is a contiguous CV-layout (X, Y, ψ) block
// (cv_game_hamiltonian.h, capture_region.h) and ψ stays the last, fastest axis:
//   V̇_p = (g/W_p)(T_p(V_p) − D_p(V_p, u_p)),   V̇_e = (g/W_e)(T_e(V_e) − D_e(V_e, u_e)),
//   Ẋ = V_p cos ψ − V_e + ω_e Y,   Ẏ = V_p sin ψ − ω_e X,   ψ̇ = ω_p − ω_e,
// ω = g u / V, |u| ≤ u_max(V) (vv/game.h's VvPlayer). P (u_p) minimises, E (u_e) maximises:
//   H(x, p) = min_{u_p} max_{u_e} p · f(x, u_p, u_e).
// The game is separable: u_p appears only in ψ̇ (through ω_p, costate p_ψ) and V̇_p (p_Vp);
// u_e in Ẋ, Ẏ, ψ̇ through ω_e with the coefficient (p_X Y − p_Y X − p_ψ) and in V̇_e (p_Ve).
// Each player's optimum is therefore vv/game.h's per-player control law with heading
// costate λ_ψ = p_ψ (P) or p_X Y − p_Y X − p_ψ (E) and speed costate λ_V = p_Vp / p_Ve
// (VvPlayerOptimalControl in vv/game.h: the same law as VvOptimalControls).
//
// Dissipation (max over both controls of |f_i|; D is monotone in |u|, so V̇ lies between
// its values at u = 0 and |u| = u_max):
//   α_Vp = max(|V̇_p(0)|, |V̇_p(u_max)|),  α_Ve likewise,
//   α_X = |V_p cos ψ − V_e| + ω_emax |Y|,  α_Y = V_p |sin ψ| + ω_emax |X|,  α_ψ = ω_pmax + ω_emax,
// with ω_max = g u_max(V)/V at the node's speeds.
//
// Units: ft, ft/s, rad, s; u dimensionless (load-factor–like, vv/game.h).
// Node cache: (cos ψ, sin ψ), which depend on ψ only (the solver keeps them per ψ node).
// Thread-safety: immutable; concurrent const calls are safe.
#ifndef PKBARRIER_LEVELSET_VV_GAME_HAMILTONIAN_H_
#define PKBARRIER_LEVELSET_VV_GAME_HAMILTONIAN_H_

#include <array>

#include "pkbarrier/levelset/hamiltonian.h"
#include "pkbarrier/vv/game.h"

namespace pkbarrier::levelset {

// Indices of the state and gradient entries.
inline constexpr int kVvPursuerSpeed = 0, kVvEvaderSpeed = 1, kVvX = 2, kVvY = 3, kVvPsi = 4;

class VvGameHamiltonian final : public Hamiltonian {
 public:
  explicit VvGameHamiltonian(const VvGame& game);

  const VvGame& game() const { return game_; }
  int dims() const override { return 5; }
  double Evaluate(const double* x, const double* p) const override;
  void PartialMaxMagnitudes(const double* x, const double* p_lo, const double* p_hi,
                            double* alpha) const override;
  bool DissipationIndependentOfGradient() const override { return true; }
  // The cache holds (cos ψ, sin ψ).
  int NodeCacheSize() const override { return 2; }
  void FillNodeCache(const double* x, double* cache) const override;
  double EvaluateCached(const double* x, const double* cache, const double* p) const override;
  bool NodeCacheDependsOnLastCoordinateOnly() const override { return true; }
  // Along a ψ line the speeds are fixed: the per-speed quantities are computed once a line.
  void EvaluateLine(const double* x, const double* last, int n, const double* const* p, const double* cache,
                    double* h) const override;
  // Lines that differ in X or Y only (the solver's block of rows) share them once.
  void EvaluateLines(const double* x, int dim, const double* coordinates, int rows, const double* last, int n,
                     const double* const* p, const double* cache, std::size_t cache_stride,
                     double* h) const override;

  // f(x, u_p, u_e) = (V̇_p, V̇_e, Ẋ, Ẏ, ψ̇) for given controls u (not turn rates).
  std::array<double, 5> Dynamics(const double* x, double u_p, double u_e) const;
  // The saddle-point controls u_p, u_e for gradient p (VvPlayerOptimalControl, the law of
  // VvOptimalControls; at an exact tie the bound wins, as there).
  void OptimalControls(const double* x, const double* p, double* u_p, double* u_e) const;

 private:
  VvGame game_;
};

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_VV_GAME_HAMILTONIAN_H_
