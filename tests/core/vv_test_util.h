// Shared fixtures of the VV tests.
#ifndef PKBARRIER_TESTS_CORE_VV_TEST_UTIL_H_
#define PKBARRIER_TESTS_CORE_VV_TEST_UTIL_H_

#include "pkbarrier/vv/game.h"

namespace pkbarrier::testing {

// The reduction oracle: F-4E lift limits but no thrust and no drag (cd0 = k1 = k2 = 0,
// a = b = c = 0), so V̇ ≡ 0 and the VV game is the CV game at the end speeds.
inline VvGame ZeroSpeedDynamicsGame() {
  AircraftParameters none;
  none.cd0 = none.k1 = none.k2 = 0.0;
  none.thrust_a_lb = none.thrust_b_lb_per_ft = none.thrust_c_lb_per_ft_s = 0.0;
  const AircraftModel model(none, 20000.0);
  VvGame game{VvPlayer(model), VvPlayer(model)};
  game.target.semi_minor_ft = 2000.0;
  return game;
}

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_CORE_VV_TEST_UTIL_H_
