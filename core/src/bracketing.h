// Private to core: the sign-change test shared by the ch. V switch-time search
// (dispersal.cc) and the VV ν search (vv_dispersal.cc). Pure; thread-safe.
#ifndef PKBARRIER_CORE_SRC_BRACKETING_H_
#define PKBARRIER_CORE_SRC_BRACKETING_H_

#include <cmath>

namespace pkbarrier::detail {

// True when neighbouring samples f_a, f_b of a heading function (rad) bracket a zero:
// both finite, of opposite sign, and less than `max_jump_rad` apart (a larger step is
// the ±π wrap of a heading, or a jump to another crossing, not a zero).
inline bool BracketsZero(double f_a, double f_b, double max_jump_rad) {
  return std::isfinite(f_a) && std::isfinite(f_b) && (f_a > 0.0) != (f_b > 0.0) &&
         std::abs(f_a - f_b) < max_jump_rad;
}

}  // namespace pkbarrier::detail

#endif  // PKBARRIER_CORE_SRC_BRACKETING_H_
