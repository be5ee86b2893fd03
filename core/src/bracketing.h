// Private to core: the bracketing the ch. V searches (dispersal.cc: the tangency ν and
// the switch time) and the VV ν search (vv/dispersal.cc) share: following an end-point
// branch from one ν sample to the next (and to a refined ν), and the sign-change tests.
// Pure; thread-safe.
#ifndef PKBARRIER_CORE_SRC_BRACKETING_H_
#define PKBARRIER_CORE_SRC_BRACKETING_H_

#include <cmath>
#include <vector>

#include "pkbarrier/endpoints.h"

namespace pkbarrier::detail {

// Two end points at neighbouring ν belong to the same branch when their contour angles
// differ by less than this (the grid step moves a root by ≲ 0.05 rad).
inline constexpr double kBranchContinuityRad = 0.3;

// The sample of `column` (the end points at the next ν; anything with a `theta`, the
// contour angle in rad) on the same branch as one at contour angle `theta`: the nearest
// within kBranchContinuityRad (the first of equals), or nullptr.
template <class Sample>
const Sample* NextOnBranch(const std::vector<Sample>& column, double theta) {
  const Sample* b = nullptr;
  for (const Sample& c : column) {
    if (std::abs(c.theta - theta) < kBranchContinuityRad &&
        (!b || std::abs(c.theta - theta) < std::abs(b->theta - theta))) {
      b = &c;
    }
  }
  return b;
}

// The end point of `points` (those of one ν) whose contour angle is nearest `theta` (rad;
// the first of equals): the branch a search follows as it refines ν. nullptr when empty.
inline const EndPoint* NearestEndPoint(const std::vector<EndPoint>& points, double theta) {
  const EndPoint* best = nullptr;
  for (const EndPoint& ep : points) {
    if (!best || std::abs(ep.theta_rad - theta) < std::abs(best->theta_rad - theta)) best = &ep;
  }
  return best;
}

// True when neighbouring samples f_a, f_b are both finite and of opposite sign.
inline bool ChangesSign(double f_a, double f_b) {
  return std::isfinite(f_a) && std::isfinite(f_b) && (f_a > 0.0) != (f_b > 0.0);
}

// True when neighbouring samples f_a, f_b of a heading function (rad) bracket a zero:
// both finite, of opposite sign, and less than `max_jump_rad` apart (a larger step is
// the ±π wrap of a heading, or a jump to another crossing, not a zero).
inline bool BracketsZero(double f_a, double f_b, double max_jump_rad) {
  return ChangesSign(f_a, f_b) && std::abs(f_a - f_b) < max_jump_rad;
}

}  // namespace pkbarrier::detail

#endif  // PKBARRIER_CORE_SRC_BRACKETING_H_
