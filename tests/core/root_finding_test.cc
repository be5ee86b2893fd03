#include "pkbarrier/root_finding.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier {
namespace {

TEST(RootFindingTest, BrentFindsASmoothRoot) {
  auto f = [](double x) { return x * x * x - 2.0 * x - 5.0; };  // Wallis's cubic
  const BracketedRoot r = BrentRoot(f, 2.0, 3.0, f(2.0), f(3.0), 1e-14);
  EXPECT_TRUE(r.converged);
  EXPECT_CLOSE(r.x, 2.0945514815423265, 1e-13);
}

// H(t_f) has a kink where λ4 changes sign: Brent must still converge.
TEST(RootFindingTest, BrentHandlesAKink) {
  auto f = [](double x) { return std::abs(x - 0.3) - 0.1 + 0.05 * x; };
  const BracketedRoot r = BrentRoot(f, 0.0, 0.3, f(0.0), f(0.3), 1e-14);
  EXPECT_TRUE(r.converged);
  EXPECT_CLOSE(f(r.x), 0.0, 1e-13);
}

TEST(RootFindingTest, BrentRejectsABracketWithoutSignChange) {
  auto f = [](double x) { return x * x + 1.0; };
  EXPECT_THROW(BrentRoot(f, -1.0, 1.0, f(-1.0), f(1.0), 1e-12), std::invalid_argument);
}

TEST(RootFindingTest, AllRootsOnGridFindsEveryRoot) {
  auto f = [](double x) { return std::sin(3.0 * x); };
  std::vector<double> grid;
  for (int i = 0; i <= 100; ++i) grid.push_back(0.05 + 3.0 * i / 100.0);
  const std::vector<BracketedRoot> roots = AllRootsOnGrid(f, grid, 1e-13);
  ASSERT_EQ(roots.size(), 2u);  // π/3 and 2π/3 in (0.05, 3.05)
  EXPECT_CLOSE(roots[0].x, M_PI / 3.0, 1e-12);
  EXPECT_CLOSE(roots[1].x, 2.0 * M_PI / 3.0, 1e-12);
}

TEST(RootFindingTest, NonFiniteSamplesBreakBrackets) {
  auto f = [](double x) { return x < 0.5 ? -1.0 : (x < 0.6 ? NAN : 1.0); };
  const std::vector<double> grid = {0.0, 0.55, 1.0};
  EXPECT_TRUE(AllRootsOnGrid(f, grid, 1e-12).empty());
}

}  // namespace
}  // namespace pkbarrier
