// The constant-velocity pursuit–evasion game in E-body coordinates (SPEC §6), the state
// x = (X, Y, ψ): the pursuer's position relative to the evader in the evader's body frame
// (X forward, Y left; X = p − 5000, Y = q in the thesis's (p, q)) and the relative heading
// ψ = x3 − x4 (rad):
//   Ẋ = Vp cos ψ − Ve + ω_e Y,   Ẏ = Vp sin ψ − ω_e X,   ψ̇ = ω_p − ω_e,
// P (pursuer, turn rate |ω_p| ≤ ω_pmax) minimises, E (evader, |ω_e| ≤ ω_emax) maximises:
//   H(x, p) = p_X (Vp cos ψ − Ve) + p_Y Vp sin ψ − ω_pmax |p_ψ| + ω_emax |p_X Y − p_Y X − p_ψ|,
// with the optimal controls ω_p* = −ω_pmax sgn p_ψ, ω_e* = ω_emax sgn(p_X Y − p_Y X − p_ψ).
// Dissipation bounds (max over both controls of |f_i|):
//   α_X = |Vp cos ψ − Ve| + ω_emax |Y|,  α_Y = Vp |sin ψ| + ω_emax |X|,  α_ψ = ω_pmax + ω_emax.
//
// The classic air3D "game of two identical cars" (Merz 1972; ToolboxLS air3D.m; the oracle in
// tests/data/merz/) is the same game in the coordinates (x, y, ψ):
//   ẋ = −v_a + v_b cos ψ + a y,  ẏ = v_b sin ψ − a x,  ψ̇ = b − a,
// with a the evader's turn rate (maximises) and b the pursuer's (minimises): X ↔ x, Y ↔ y,
// Vp ↔ v_b, Ve ↔ v_a, ω_e ↔ a, ω_p ↔ b (FromAir3d).
//
// Units: positions ft (or air3D's unit), angles rad, speeds per s, turn rates rad/s.
// Node cache: (cos ψ, sin ψ), which depend on ψ only (the solver keeps them per ψ node).
// Thread-safety: immutable; concurrent const calls are safe.
#ifndef PKBARRIER_LEVELSET_CV_GAME_HAMILTONIAN_H_
#define PKBARRIER_LEVELSET_CV_GAME_HAMILTONIAN_H_

#include <array>

#include "pkbarrier/levelset/hamiltonian.h"

namespace pkbarrier::levelset {

struct CvGameParameters {
  double pursuer_speed = 5.0;     // Vp > 0
  double evader_speed = 5.0;      // Ve ≥ 0
  double pursuer_max_turn = 1.0;  // ω_pmax ≥ 0, rad/s
  double evader_max_turn = 1.0;   // ω_emax ≥ 0, rad/s
};

// air3D's parameters (ToolboxLS air3D.m names): v_a evader speed, v_b pursuer speed,
// a_max evader turn-rate bound, b_max pursuer turn-rate bound.
struct Air3dParameters {
  double v_a = 5.0;
  double v_b = 5.0;
  double a_max = 1.0;
  double b_max = 1.0;
};

class CvGameHamiltonian final : public Hamiltonian {
 public:
  // Throws std::invalid_argument for a non-finite or negative parameter or Vp = 0.
  explicit CvGameHamiltonian(const CvGameParameters& parameters);
  static CvGameHamiltonian FromAir3d(const Air3dParameters& air3d);

  const CvGameParameters& parameters() const { return parameters_; }
  int dims() const override { return 3; }
  double Evaluate(const double* x, const double* p) const override;
  void PartialMaxMagnitudes(const double* x, const double* p_lo, const double* p_hi,
                            double* alpha) const override;
  bool DissipationIndependentOfGradient() const override { return true; }
  // The cache holds (cos ψ, sin ψ).
  int NodeCacheSize() const override { return 2; }
  void FillNodeCache(const double* x, double* cache) const override;
  double EvaluateCached(const double* x, const double* cache, const double* p) const override;
  // cos ψ and sin ψ depend on ψ = x[2], the last coordinate, only.
  bool NodeCacheDependsOnLastCoordinateOnly() const override { return true; }
  // EvaluateCached along a ψ line in one vectorised loop (simd_clones.h); a null cache falls
  // back to Evaluate.
  void EvaluateLine(const double* x, const double* last, int n, const double* const* p, const double* cache,
                    double* h) const override;

  // f(x, ω_p, ω_e) = (Ẋ, Ẏ, ψ̇) for given turn rates (for brute-force checks and simulation).
  std::array<double, 3> Dynamics(const double* x, double omega_p, double omega_e) const;
  // The saddle-point turn rates for gradient p (ties, sgn 0, give 0: a singular arc).
  void OptimalControls(const double* x, const double* p, double* omega_p, double* omega_e) const;

 private:
  CvGameParameters parameters_;
};

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_CV_GAME_HAMILTONIAN_H_
