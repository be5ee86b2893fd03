#include "pkbarrier/levelset/time_integration.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier::levelset {
namespace {

// The observed order of the global error at τ = 1 must reach this fraction of the formal one.
constexpr double kOrderMargin = 0.9;

// dV/dτ = −V, V(0) = (1, 2): error at τ = 1 with n equal steps.
double DecayError(TimeScheme scheme, int n) {
  TvdRungeKutta rk(scheme, 2);
  double v[2] = {1.0, 2.0};
  const double dt = 1.0 / n;
  const TvdRungeKutta::Rhs rhs = [](const double* u, double* out) {
    out[0] = -u[0];
    out[1] = -u[1];
    return 1.0;
  };
  const TvdRungeKutta::StepSize step = [dt](double) { return dt; };
  for (int i = 0; i < n; ++i) EXPECT_EQ(rk.Step(rhs, step, v), dt);
  return std::max(std::abs(v[0] - std::exp(-1.0)), std::abs(v[1] - 2.0 * std::exp(-1.0)));
}

TEST(TvdRungeKuttaTest, ErrorsShrinkLikeDtToTheOrder) {
  for (TimeScheme s : {TimeScheme::kRk1, TimeScheme::kRk2, TimeScheme::kRk3}) {
    const double e1 = DecayError(s, 20), e2 = DecayError(s, 40), e3 = DecayError(s, 80);
    const double order = std::log2(e2 / e3);
    std::printf("%s: errors %.3e %.3e %.3e, observed order %.3f\n", TimeSchemeToString(s), e1, e2, e3, order);
    EXPECT_GE(order, kOrderMargin * TimeSchemeOrder(s)) << TimeSchemeToString(s);
    EXPECT_LE(order, TimeSchemeOrder(s) + 0.3) << TimeSchemeToString(s);
  }
}

TEST(TvdRungeKuttaTest, RejectedStepLeavesValuesUnchanged) {
  TvdRungeKutta rk(TimeScheme::kRk3, 1);
  double v[1] = {3.0};
  const double dt = rk.Step([](const double*, double* out) { out[0] = 1.0; return 1.0; },
                            [](double) { return std::nan(""); }, v);
  EXPECT_TRUE(std::isnan(dt));
  EXPECT_EQ(v[0], 3.0);
}

TEST(TimeSchemeTest, StringRoundTrip) {
  for (TimeScheme s : {TimeScheme::kRk1, TimeScheme::kRk2, TimeScheme::kRk3}) {
    TimeScheme back = TimeScheme::kRk1;
    ASSERT_TRUE(StringToTimeScheme(TimeSchemeToString(s), &back));
    EXPECT_EQ(back, s);
  }
  TimeScheme s = TimeScheme::kRk2;
  EXPECT_FALSE(StringToTimeScheme("rk4", &s));
  EXPECT_EQ(s, TimeScheme::kRk2);
}

}  // namespace
}  // namespace pkbarrier::levelset
