#include "pkbarrier/target.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pkbarrier {

double PkFromSemiMinor(const PkContourModel& model, double a) {
  const double r = a / model.zero_contour_semi_minor_ft;
  return 1.0 - r * r;  // (4-9), a0 = 3000 ft: P_K = 1 − a²/9e6
}

double SemiMinorFromPk(const PkContourModel& model, double pk) {
  if (!(pk > 0.0 && pk < 1.0)) {
    throw std::invalid_argument("pk must be within (0, 1), got " + std::to_string(pk));
  }
  return model.zero_contour_semi_minor_ft * std::sqrt(1.0 - pk);
}

EBodyPosition ToEBody(const PkContourModel& model, double x1, double x2, double x4) {
  const double c = std::cos(x4), s = std::sin(x4);
  return {model.offset_ft + x1 * c + x2 * s, -x1 * s + x2 * c};  // (4-7, 4-8)
}

double WrapAngle(double angle) {
  double w = std::remainder(angle, 2.0 * M_PI);  // [−π, π]
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

double TerminalContour::Phi(const Eigen::Vector4d& x) const {
  const EBodyPosition pq = ToEBody(model, x[0], x[1], x[3]);
  const double a2 = semi_minor_ft * semi_minor_ft;
  const double k2 = model.eccentricity_k * model.eccentricity_k;
  return pq.p_ft * pq.p_ft / a2 + pq.q_ft * pq.q_ft / (k2 * a2);  // (4-6)
}

Eigen::Vector4d TerminalContour::PhiGradient(const Eigen::Vector4d& x) const {
  const double c = std::cos(x[3]), s = std::sin(x[3]);
  const EBodyPosition pq = ToEBody(model, x[0], x[1], x[3]);
  const double a2 = semi_minor_ft * semi_minor_ft;
  const double k2 = model.eccentricity_k * model.eccentricity_k;
  const double dphi_dp = 2.0 * pq.p_ft / a2;
  const double dphi_dq = 2.0 * pq.q_ft / (k2 * a2);
  // p, q as functions of x: ∂p/∂x1 = c, ∂p/∂x2 = s, ∂p/∂x4 = q;
  //                         ∂q/∂x1 = −s, ∂q/∂x2 = c, ∂q/∂x4 = −(p − offset).
  Eigen::Vector4d g;
  g[0] = dphi_dp * c - dphi_dq * s;
  g[1] = dphi_dp * s + dphi_dq * c;
  g[2] = 0.0;
  g[3] = dphi_dp * pq.q_ft - dphi_dq * (pq.p_ft - model.offset_ft);
  return g;
}

double TerminalContour::PkAt(const Eigen::Vector4d& x) const {
  const double r = semi_minor_ft / model.zero_contour_semi_minor_ft;
  return 1.0 - Phi(x) * r * r;
}

double BoresightResidual(const Eigen::Vector4d& x) {
  return x[0] * std::sin(x[2]) - x[1] * std::cos(x[2]);
}

bool IsBoresighted(const Eigen::Vector4d& x, double tolerance_rad) {
  const double range = std::hypot(x[0], x[1]);
  if (range == 0.0) return false;
  const double toward = -(x[0] * std::cos(x[2]) + x[1] * std::sin(x[2]));  // > 0: pointing at E
  return toward > 0.0 && std::abs(std::atan2(BoresightResidual(x), toward)) <= tolerance_rad;
}

double BoresightHeading(double x1, double x2) { return std::atan2(-x2, -x1); }

double TanBoresightConstraint(const Eigen::Vector4d& x) { return std::tan(x[2]) - x[1] / x[0]; }

Eigen::Vector4d TanBoresightGradient(const Eigen::Vector4d& x) {
  const double c = std::cos(x[2]);
  return {x[1] / (x[0] * x[0]), -1.0 / x[0], 1.0 / (c * c), 0.0};  // (4-10), ν terms
}

}  // namespace pkbarrier
