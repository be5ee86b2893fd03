// Shared test helpers: one ExpectClose, named tolerances live in each test file.
#ifndef PKBARRIER_TESTS_TEST_UTIL_H_
#define PKBARRIER_TESTS_TEST_UTIL_H_

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace pkbarrier::testing {

// True in an AddressSanitizer build: the heavy level-set tests skip there (minutes).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif
// True with optimisation (NDEBUG, as Release builds): tests that take minutes unoptimised
// skip otherwise.
#ifdef NDEBUG
inline constexpr bool kOptimised = true;
#else
inline constexpr bool kOptimised = false;
#endif

// |actual − expected| ≤ tolerance, with both values in the failure message.
inline ::testing::AssertionResult IsClose(double actual, double expected, double tolerance) {
  if (std::isfinite(actual) && std::abs(actual - expected) <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "actual " << actual << " vs expected " << expected
                                       << " (|diff| = " << std::abs(actual - expected)
                                       << " > tolerance " << tolerance << ")";
}

}  // namespace pkbarrier::testing

#define EXPECT_CLOSE(actual, expected, tolerance) \
  EXPECT_TRUE(::pkbarrier::testing::IsClose((actual), (expected), (tolerance)))

#endif  // PKBARRIER_TESTS_TEST_UTIL_H_
