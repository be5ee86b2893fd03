// The terminal set of the capture-region game and its target function l(x) for the
// level-set solver (issue 4; SPEC §2, §6).
//
// States are E-body coordinates x = (X, Y, ψ): P's position relative to E in E's body
// frame (X forward, Y left, ft; X = p − offset, Y = q in the thesis's (p, q), 4-7/4-8) and
// the relative heading ψ = x3 − x4 (rad). The solver needs a function whose zero sub-level
// set is the terminal set:
//   - kPkBoresight, the thesis's terminal set: P_K ≥ P_K* (inside the contour ellipse
//     φ = p²/a² + q²/(K²a²) ≤ 1, 4-6) AND off-boresight |ε| ≤ δ, where
//       ε = atan2(X sin ψ − Y cos ψ, −X cos ψ − Y sin ψ)          (SPEC §6)
//     is the angle between P's velocity and the line of sight P→E. The intersection is
//       l(x) = max( a(√φ − 1),  s·(|ε| − δ) ),
//     a(√φ − 1) in ft (the exact distance to the contour along the p axis) and s the
//     explicit angle scale in ft per rad that turns the boresight angle into feet. The set
//     {l ≤ 0} does not depend on s; the computed capture region does on coarse ψ grids
//     (issue 4's guidance), which docs/LEVELSET.md's convergence study shows goes away.
//     The thesis's exact boresight (2-6) is the limit δ → 0.
//   - kCircle, a gun's kill radius R (and the air3D oracle): l(x) = √(X² + Y²) − R.
//
// Units: ft, rad. Thread-safety: a plain value; const methods are reentrant.
#ifndef PKBARRIER_CAPTURE_CAPTURE_TARGET_H_
#define PKBARRIER_CAPTURE_CAPTURE_TARGET_H_

#include <string>

#include "pkbarrier/target.h"

namespace pkbarrier::capture {

enum class TargetShape { kPkBoresight, kCircle };
const char* TargetShapeToString(TargetShape shape);  // "pk_boresight", "circle"
bool StringToTargetShape(const std::string& name, TargetShape* shape);

// ε (rad, in (−π, π]): the off-boresight angle of P's velocity from the line of sight to E.
// ε = 0 when P points straight at E; for Y = 0 and X < 0 (P behind E), ε = −ψ.
double OffBoresightAngle(double x_ft, double y_ft, double psi_rad);

struct CaptureTarget {
  TargetShape shape = TargetShape::kPkBoresight;
  // kPkBoresight: the P_K* contour (semi-minor a, the contour model's offset, K, a0).
  TerminalContour contour;
  // kPkBoresight: δ, rad, in (0, π/2).
  double boresight_tolerance_rad = 2.0 * 3.14159265358979323846 / 180.0;
  // kPkBoresight: s, ft per rad, > 0. The default is the contour offset (5000 ft): one
  // radian of boresight error counts as far as the P_K = 1 point is from E.
  double angle_scale_ft = 5000.0;
  // kCircle: R, ft, > 0.
  double radius_ft = 5.0;

  // Names the field, its value and the rule.
  bool IsValid(std::string* error) const;
  // l(X, Y, ψ), ft: ≤ 0 exactly on the terminal set.
  double Evaluate(double x_ft, double y_ft, double psi_rad) const;
  bool Contains(double x_ft, double y_ft, double psi_rad) const { return Evaluate(x_ft, y_ft, psi_rad) <= 0.0; }
  // p − X: the contour model's offset for kPkBoresight (p = X + offset), 0 for kCircle.
  double POffsetFt() const;
};

}  // namespace pkbarrier::capture

#endif  // PKBARRIER_CAPTURE_CAPTURE_TARGET_H_
