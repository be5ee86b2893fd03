// The terminal set: P_K contours and the boresight condition (thesis ch. II, IV;
// SPEC §2). All positions in ft, angles in rad.
//
// E-body coordinates (4-7, 4-8): p = offset + x1 cos x4 + x2 sin x4,
// q = −x1 sin x4 + x2 cos x4; p along E's heading, p = 0 at the P_K = 1 point
// `offset` ft behind E. Contour "a" is the ellipse p²/a² + q²/(K² a²) = 1 and
// P_K = 1 − a²/a0² (2-5, 4-9 corrected).
#ifndef PKBARRIER_TARGET_H_
#define PKBARRIER_TARGET_H_

#include <Eigen/Core>

namespace pkbarrier {

// The thesis's P_K region, as data.
struct PkContourModel {
  double offset_ft = 5000.0;                   // P_K = 1 point, ft behind E
  double eccentricity_k = 2.0;                 // semi-major / semi-minor (K in 2-5)
  double zero_contour_semi_minor_ft = 3000.0;  // a0: the P_K = 0 contour
};

double PkFromSemiMinor(const PkContourModel& model, double semi_minor_ft);
double SemiMinorFromPk(const PkContourModel& model, double pk);

struct EBodyPosition {
  double p_ft = 0.0;
  double q_ft = 0.0;
};
// (4-7, 4-8): position of P relative to E in E's body frame.
EBodyPosition ToEBody(const PkContourModel& model, double x1_ft, double x2_ft,
                      double x4_rad);

// Wraps an angle to (−π, π].
double WrapAngle(double angle_rad);

// One P_K contour: the terminal objective of a game. Immutable.
struct TerminalContour {
  PkContourModel model;
  double semi_minor_ft = 2000.0;  // a

  double Pk() const { return PkFromSemiMinor(model, semi_minor_ft); }
  // φ = p²/a² + q²/(K² a²) (4-6), the payoff P minimises; φ = 1 on the contour.
  double Phi(const Eigen::Vector4d& x) const;
  // ∂φ/∂x in the x frame (4 components; ∂φ/∂x3 = 0).
  Eigen::Vector4d PhiGradient(const Eigen::Vector4d& x) const;
  // P_K at the state (1 − φ a²/a0²).
  double PkAt(const Eigen::Vector4d& x) const;
};

// Boresight (2-6): P's velocity points AT E. Cross-product form
// x1 sin x3 − x2 cos x3 = 0 together with x1 cos x3 + x2 sin x3 < 0.
double BoresightResidual(const Eigen::Vector4d& x);
bool IsBoresighted(const Eigen::Vector4d& x, double tolerance_rad);
// The boresight heading x3 = atan2(−x2, −x1) (the principal branch atan2(x2, x1)
// points away from E and gives wrong end points).
double BoresightHeading(double x1_ft, double x2_ft);
// The thesis's form χ = tan x3 − x2/x1 (4-3) and its gradient. Its multiplier ν is
// the one of Figs 4–5 and Table I, so the transversality conditions use this form;
// the geometry uses the cross-product form above.
double TanBoresightConstraint(const Eigen::Vector4d& x);
Eigen::Vector4d TanBoresightGradient(const Eigen::Vector4d& x);

}  // namespace pkbarrier

#endif  // PKBARRIER_TARGET_H_
