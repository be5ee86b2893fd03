// Polling for the tests that must wait for a state another thread or process reaches: a
// condition checked every 10 ms up to a deadline, instead of a fixed sleep that a loaded
// machine can outlast.
#ifndef PKBARRIER_TESTS_SUPPORT_WAIT_UNTIL_H_
#define PKBARRIER_TESTS_SUPPORT_WAIT_UNTIL_H_

#include <chrono>
#include <thread>

namespace pkbarrier::testing {

// Polls `condition` every 10 ms until it holds or `timeout` passes; whether it held.
template <typename Condition>
bool WaitUntil(Condition condition, std::chrono::steady_clock::duration timeout = std::chrono::seconds(10)) {
  for (const auto until = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < until;
       std::this_thread::sleep_for(std::chrono::milliseconds(10))) {
    if (condition()) return true;
  }
  return condition();
}

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_WAIT_UNTIL_H_
