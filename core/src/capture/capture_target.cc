#include "pkbarrier/capture/capture_target.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pkbarrier::capture {
namespace {
constexpr double kHalfPi = 1.57079632679489661923;
}  // namespace

const char* TargetShapeToString(TargetShape shape) {
  switch (shape) {
    case TargetShape::kPkBoresight: return "pk_boresight";
    case TargetShape::kCircle: return "circle";
  }
  return "unknown";
}

bool StringToTargetShape(const std::string& name, TargetShape* shape) {
  for (TargetShape s : {TargetShape::kPkBoresight, TargetShape::kCircle}) {
    if (name == TargetShapeToString(s)) {
      *shape = s;
      return true;
    }
  }
  return false;
}

double OffBoresightAngle(double x_ft, double y_ft, double psi_rad) {
  const double c = std::cos(psi_rad), s = std::sin(psi_rad);
  // The line of sight P→E is (−X, −Y); P's velocity direction is (cos ψ, sin ψ). ε is the
  // signed angle from the velocity to the line of sight: atan2(v × los, v · los).
  return std::atan2(x_ft * s - y_ft * c, -x_ft * c - y_ft * s);
}

bool CaptureTarget::IsValid(std::string* error) const {
  std::ostringstream os;
  if (shape == TargetShape::kCircle) {
    if (!(std::isfinite(radius_ft) && radius_ft > 0.0)) os << "radius_ft = " << radius_ft << " must be finite and > 0";
  } else {
    const PkContourModel& m = contour.model;
    if (!(std::isfinite(contour.semi_minor_ft) && contour.semi_minor_ft > 0.0)) {
      os << "contour.semi_minor_ft = " << contour.semi_minor_ft << " must be finite and > 0";
    } else if (!(std::isfinite(m.eccentricity_k) && m.eccentricity_k > 0.0 && std::isfinite(m.offset_ft))) {
      os << "contour model must have a finite offset and eccentricity > 0";
    } else if (!(boresight_tolerance_rad > 0.0 && boresight_tolerance_rad < kHalfPi)) {
      os << "boresight_tolerance_rad = " << boresight_tolerance_rad << " must lie in (0, pi/2)";
    } else if (!(std::isfinite(angle_scale_ft) && angle_scale_ft > 0.0)) {
      os << "angle_scale_ft = " << angle_scale_ft << " must be finite and > 0";
    }
  }
  if (os.tellp() == 0) return true;
  if (error) *error = os.str();
  return false;
}

double CaptureTarget::Evaluate(double x_ft, double y_ft, double psi_rad) const {
  if (shape == TargetShape::kCircle) return std::hypot(x_ft, y_ft) - radius_ft;
  const double a = contour.semi_minor_ft, k = contour.model.eccentricity_k;
  const double p = x_ft + contour.model.offset_ft, q = y_ft;
  // φ (4-6) in the E-body frame; a(√φ − 1) vanishes on the contour, = |p| − a on q = 0.
  const double phi = (p * p) / (a * a) + (q * q) / (k * k * a * a);
  const double contour_part = a * (std::sqrt(phi) - 1.0);
  const double boresight_part =
      angle_scale_ft * (std::abs(OffBoresightAngle(x_ft, y_ft, psi_rad)) - boresight_tolerance_rad);
  return std::max(contour_part, boresight_part);
}

double CaptureTarget::POffsetFt() const {
  return shape == TargetShape::kCircle ? 0.0 : contour.model.offset_ft;
}

}  // namespace pkbarrier::capture
