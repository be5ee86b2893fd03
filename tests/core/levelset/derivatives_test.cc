#include "pkbarrier/levelset/derivatives.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier::levelset {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A scheme that is exact on a polynomial reproduces its derivative up to rounding of
// differences of O(1) values divided by h ~ 0.1: ~1e-14·10 per operation; 1e-9 is loose.
constexpr double kExactTolerance = 1e-9;
// The observed order on sin(x) must reach this fraction of the formal order.
constexpr double kOrderMargin = 0.8;

const SpatialScheme kSchemes[] = {SpatialScheme::kUpwind1, SpatialScheme::kEno2, SpatialScheme::kEno3,
                                  SpatialScheme::kWeno5};

// The polynomial degree each scheme differentiates exactly.
int ExactDegree(SpatialScheme s) {
  switch (s) {
    case SpatialScheme::kUpwind1: return 1;
    case SpatialScheme::kEno2: return 2;
    case SpatialScheme::kEno3: return 3;
    case SpatialScheme::kWeno5: return 3;
  }
  return 0;
}

TEST(PadLineTest, PeriodicGhostsWrap) {
  const double line[] = {1, 2, 3, 4};
  double padded[10];
  PadLine(BoundaryKind::kPeriodic, line, 4, 3, padded);
  const double expected[] = {2, 3, 4, 1, 2, 3, 4, 1, 2, 3};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(padded[i], expected[i]) << i;
}

TEST(PadLineTest, PeriodicGhostsWiderThanTheLine) {
  const double line[] = {5, 7};
  double padded[8];
  PadLine(BoundaryKind::kPeriodic, line, 2, 3, padded);
  const double expected[] = {7, 5, 7, 5, 7, 5, 7, 5};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(padded[i], expected[i]) << i;
}

TEST(PadLineTest, ExtrapolationIsLinear) {
  const double line[] = {1, 2, 4};
  double padded[7];
  PadLine(BoundaryKind::kExtrapolate, line, 3, 2, padded);
  const double expected[] = {-1, 0, 1, 2, 4, 6, 8};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(padded[i], expected[i]) << i;
  EXPECT_THROW(PadLine(BoundaryKind::kExtrapolate, line, 1, 2, padded), std::invalid_argument);
}

// Each scheme on a random polynomial of its exact degree, ghosts filled with exact values.
TEST(LineDerivativesTest, ExactOnPolynomialsOfTheirOrder) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  const int n = 12;
  const double h = 0.1, x0 = -0.4;
  for (SpatialScheme s : kSchemes) {
    const int g = GhostCells(s), deg = ExactDegree(s);
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<double> c(static_cast<std::size_t>(deg + 1));
      for (double& v : c) v = coef(rng);
      auto f = [&](double x) {
        double y = 0.0;
        for (int k = deg; k >= 0; --k) y = y * x + c[static_cast<std::size_t>(k)];
        return y;
      };
      auto df = [&](double x) {
        double y = 0.0;
        for (int k = deg; k >= 1; --k) y = y * x + k * c[static_cast<std::size_t>(k)];
        return y;
      };
      std::vector<double> padded(static_cast<std::size_t>(n + 2 * g)), dd(3 * padded.size()), dm(n), dp(n);
      for (int j = 0; j < n + 2 * g; ++j) padded[static_cast<std::size_t>(j)] = f(x0 + (j - g) * h);
      LineDerivatives(s, padded.data(), n, h, dd.data(), dm.data(), dp.data());
      for (int i = 0; i < n; ++i) {
        const double exact = df(x0 + i * h);
        EXPECT_CLOSE(dm[static_cast<std::size_t>(i)], exact, kExactTolerance) << SpatialSchemeToString(s) << " D- " << i;
        EXPECT_CLOSE(dp[static_cast<std::size_t>(i)], exact, kExactTolerance) << SpatialSchemeToString(s) << " D+ " << i;
      }
    }
  }
}

// One degree more is not exact (the test above is not vacuous): ENO2 on x³ has error ~h².
TEST(LineDerivativesTest, Eno2IsNotExactOnCubics) {
  const int n = 4, g = 2;
  const double h = 0.1;
  std::vector<double> padded(n + 2 * g), dd(3 * padded.size()), dm(n), dp(n);
  for (int j = 0; j < n + 2 * g; ++j) padded[static_cast<std::size_t>(j)] = std::pow((j - g) * h, 3);
  LineDerivatives(SpatialScheme::kEno2, padded.data(), n, h, dd.data(), dm.data(), dp.data());
  EXPECT_GT(std::abs(dm[2] - 3.0 * 0.04), 1e-4);
}

// On a 2-D grid with extrapolated boundaries, every scheme is exact on a linear function at
// every node, boundary nodes included (linear extrapolation preserves linear data), along
// both the strided and the contiguous dimension.
TEST(UpwindDerivativesTest, LinearDataExactEverywhereWithExtrapolation) {
  const Grid grid({{-1.0, 1.0, 7, BoundaryKind::kExtrapolate}, {0.0, 3.0, 9, BoundaryKind::kExtrapolate}});
  const std::vector<double> v = grid.Sample([](const Grid::Point& x) { return 2.0 * x[0] - 0.5 * x[1] + 1.0; });
  for (SpatialScheme s : kSchemes) {
    for (int d = 0; d < 2; ++d) {
      std::vector<double> dm, dp;
      UpwindDerivatives(grid, s, d, v, &dm, &dp);
      const double exact = d == 0 ? 2.0 : -0.5;
      for (std::size_t i = 0; i < grid.size(); ++i) {
        EXPECT_CLOSE(dm[i], exact, kExactTolerance) << SpatialSchemeToString(s) << " dim " << d << " node " << i;
        EXPECT_CLOSE(dp[i], exact, kExactTolerance) << SpatialSchemeToString(s) << " dim " << d << " node " << i;
      }
    }
  }
}

// Max-norm error of D⁻ and D⁺ for sin(x) on a periodic grid of n nodes, along dimension
// `dim` of a 2-D grid (the other dimension constant), so the periodic padding is exercised.
double SineError(SpatialScheme s, int n, int dim) {
  std::vector<GridAxis> axes(2, GridAxis{0.0, 1.0, 3, BoundaryKind::kExtrapolate});
  axes[static_cast<std::size_t>(dim)] = GridAxis{0.0, 2.0 * kPi, n, BoundaryKind::kPeriodic};
  const Grid grid(axes);
  const std::vector<double> v = grid.Sample([dim](const Grid::Point& x) { return std::sin(x[static_cast<std::size_t>(dim)] + 0.3); });
  std::vector<double> dm, dp;
  UpwindDerivatives(grid, s, dim, v, &dm, &dp);
  double err = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double exact = std::cos(grid.NodeCoordinates(i)[static_cast<std::size_t>(dim)] + 0.3);
    err = std::max({err, std::abs(dm[i] - exact), std::abs(dp[i] - exact)});
  }
  return err;
}

TEST(UpwindDerivativesTest, ObservedOrderOnSineMatchesFormalOrder) {
  for (SpatialScheme s : kSchemes) {
    for (int dim = 0; dim < 2; ++dim) {
      const double e1 = SineError(s, 40, dim), e2 = SineError(s, 80, dim), e3 = SineError(s, 160, dim);
      const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
      std::printf("%-8s dim %d: max errors %.3e %.3e %.3e, observed orders %.2f %.2f\n", SpatialSchemeToString(s),
                  dim, e1, e2, e3, order1, order2);
      EXPECT_GE(order2, kOrderMargin * SchemeOrder(s)) << SpatialSchemeToString(s);
    }
  }
}

// The across-lines cases: random values on a grid of `nodes` × 6 (dimension 0 differentiated,
// `boundary` on it), for every scheme that fits; f(grid, values, scheme, along-line D⁻, D⁺,
// label) — grids so short that ghosts are needed on both sides at once.
template <typename F>
void ForEachAcrossLinesCase(unsigned seed, F&& f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  for (BoundaryKind boundary : {BoundaryKind::kExtrapolate, BoundaryKind::kPeriodic}) {
    for (int nodes : {4, 5, 11}) {
      const Grid grid({{-1.0, 1.0, nodes, boundary}, {0.0, 3.0, 6, BoundaryKind::kExtrapolate}});
      std::vector<double> v(grid.size());
      for (double& x : v) x = value(rng);
      for (SpatialScheme s : kSchemes) {
        if (nodes < GhostCells(s) + 1) continue;
        std::vector<double> dm, dp;
        UpwindDerivatives(grid, s, 0, v, &dm, &dp);
        const std::string label = std::string(SpatialSchemeToString(s)) + " " + BoundaryKindToString(boundary) +
                                  " nodes " + std::to_string(nodes);
        f(grid, v, s, dm, dp, label);
      }
    }
  }
}

// The solver's across-lines path (StencilLines + DerivativesAcrossLines, n lines side by
// side) must give the along-line values (UpwindDerivatives) bit for bit, for every scheme and
// boundary kind.
TEST(DerivativesAcrossLinesTest, EqualsAlongLineDerivativesBitForBit) {
  ForEachAcrossLinesCase(11, [](const Grid& grid, const std::vector<double>& v, SpatialScheme s,
                                const std::vector<double>& dm, const std::vector<double>& dp, const std::string& label) {
    const int g = GhostCells(s), n = grid.nodes(1), nodes = grid.nodes(0);
    const BoundaryKind boundary = grid.axis(0).boundary;
    std::vector<double> ghosts(static_cast<std::size_t>(2 * g * n)), am(n), ap(n);
    const double* lines[7];
    for (int i = 0; i < nodes; ++i) {
      const double* row = v.data() + static_cast<std::size_t>(i) * grid.stride(0);
      StencilLines(boundary, row, grid.stride(0), i, nodes, g, n, ghosts.data(), lines);
      DerivativesAcrossLines(s, lines, n, grid.spacing(0), am.data(), ap.data());
      const std::size_t at = static_cast<std::size_t>(i * n);
      EXPECT_EQ(std::memcmp(am.data(), dm.data() + at, am.size() * sizeof(double)), 0) << label << " row " << i;
      EXPECT_EQ(std::memcmp(ap.data(), dp.data() + at, ap.size() * sizeof(double)), 0) << label << " row " << i;
    }
  });
  const double line[] = {1.0};
  const double* lines[3];
  EXPECT_THROW(StencilLines(BoundaryKind::kExtrapolate, line, 1, 0, 1, 1, 1, nullptr, lines), std::invalid_argument);
}

// A run of consecutive lines (StencilLineRun + DerivativesAcrossLineRun, WENO5's indicators
// shared between neighbouring lines; the solver's path for the second-to-last dimension) must
// give the along-line values bit for bit too, for every run inside the grid.
TEST(DerivativesAcrossLinesTest, RunsEqualAlongLineDerivativesBitForBit) {
  ForEachAcrossLinesCase(12, [](const Grid& grid, const std::vector<double>& v, SpatialScheme s,
                                const std::vector<double>& dm, const std::vector<double>& dp, const std::string& label) {
    const int g = GhostCells(s), n = grid.nodes(1), nodes = grid.nodes(0);
    for (int first = 0; first < nodes; ++first) {
      for (int count = 1; first + count <= nodes; ++count) {
        const std::size_t run = static_cast<std::size_t>(count * n);
        std::vector<double> ghosts(static_cast<std::size_t>(2 * g * n)), am(run), ap(run);
        std::vector<double> differences(static_cast<std::size_t>((count + 2 * g + 1) * n));
        std::vector<const double*> lines(static_cast<std::size_t>(count + 2 * g));
        const double* row = v.data() + static_cast<std::size_t>(first) * grid.stride(0);
        StencilLineRun(grid.axis(0).boundary, row, grid.stride(0), first, count, nodes, g, n, ghosts.data(),
                       lines.data());
        DerivativesAcrossLineRun(s, lines.data(), count, n, grid.spacing(0), differences.data(), am.data(), ap.data());
        const std::size_t at = static_cast<std::size_t>(first * n);
        const std::string what = label + " run " + std::to_string(first) + "+" + std::to_string(count);
        EXPECT_EQ(std::memcmp(am.data(), dm.data() + at, run * sizeof(double)), 0) << what;
        EXPECT_EQ(std::memcmp(ap.data(), dp.data() + at, run * sizeof(double)), 0) << what;
      }
    }
  });
  const double line[] = {1.0, 2.0};
  const double* lines[8];
  EXPECT_THROW(StencilLineRun(BoundaryKind::kExtrapolate, line, 1, 1, 2, 2, 3, 1, nullptr, lines),
               std::invalid_argument);
}

// Several padded lines back to back (PaddedLinesDerivatives, WENO5's loops over them all at
// once; the solver's path for the last dimension) must give LineDerivatives line by line, bit
// for bit.
TEST(LineDerivativesTest, PaddedLinesEqualLineByLineBitForBit) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  for (BoundaryKind boundary : {BoundaryKind::kExtrapolate, BoundaryKind::kPeriodic}) {
    for (SpatialScheme s : kSchemes) {
      for (int n : {2, 5, 11}) {
        const int g = GhostCells(s), m = n + 2 * g;
        for (int count = 1; count <= 5; ++count) {
          const std::size_t total = static_cast<std::size_t>(count * m);
          std::vector<double> padded(total), differences(3 * total), dm(count * n), dp(count * n);
          std::vector<double> line(n), one_dm(n), one_dp(n);
          std::vector<double> one_differences(static_cast<std::size_t>(3 * m));
          for (int j = 0; j < count; ++j) {
            for (double& x : line) x = value(rng);
            PadLine(boundary, line.data(), n, g, padded.data() + j * m);
          }
          PaddedLinesDerivatives(s, padded.data(), count, n, 0.3, differences.data(), dm.data(), dp.data());
          for (int j = 0; j < count; ++j) {
            LineDerivatives(s, padded.data() + j * m, n, 0.3, one_differences.data(), one_dm.data(), one_dp.data());
            const std::string what = std::string(SpatialSchemeToString(s)) + " " + BoundaryKindToString(boundary) +
                                     " n " + std::to_string(n) + " line " + std::to_string(j) + " of " +
                                     std::to_string(count);
            EXPECT_EQ(std::memcmp(one_dm.data(), dm.data() + j * n, n * sizeof(double)), 0) << what;
            EXPECT_EQ(std::memcmp(one_dp.data(), dp.data() + j * n, n * sizeof(double)), 0) << what;
          }
        }
      }
    }
  }
}

TEST(SpatialSchemeTest, StringRoundTrip) {
  for (SpatialScheme s : kSchemes) {
    SpatialScheme back = SpatialScheme::kUpwind1;
    ASSERT_TRUE(StringToSpatialScheme(SpatialSchemeToString(s), &back));
    EXPECT_EQ(back, s);
  }
  SpatialScheme s = SpatialScheme::kEno2;
  EXPECT_FALSE(StringToSpatialScheme("weno7", &s));
  EXPECT_EQ(s, SpatialScheme::kEno2);
}

}  // namespace
}  // namespace pkbarrier::levelset
