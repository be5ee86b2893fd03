#include "pkbarrier/levelset/grid.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier::levelset {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Multilinear interpolation reproduces multilinear functions up to rounding.
constexpr double kRoundoffTolerance = 1e-12;

Grid MakeGrid() {
  return Grid({{-1.0, 3.0, 5, BoundaryKind::kExtrapolate},
               {0.0, 2.0, 3, BoundaryKind::kExtrapolate},
               {-kPi, kPi, 8, BoundaryKind::kPeriodic}});
}

TEST(GridTest, SpacingStridesAndPeriodicEndpointExcluded) {
  const Grid g = MakeGrid();
  EXPECT_EQ(g.dims(), 3);
  EXPECT_EQ(g.size(), 5u * 3u * 8u);
  EXPECT_DOUBLE_EQ(g.spacing(0), 1.0);
  EXPECT_DOUBLE_EQ(g.spacing(1), 1.0);
  EXPECT_DOUBLE_EQ(g.spacing(2), 2.0 * kPi / 8.0);
  EXPECT_EQ(g.stride(2), 1u);
  EXPECT_EQ(g.stride(1), 8u);
  EXPECT_EQ(g.stride(0), 24u);
  EXPECT_DOUBLE_EQ(g.Coordinate(0, 4), 3.0);                    // endpoint is a node
  EXPECT_DOUBLE_EQ(g.Coordinate(2, 7), kPi - 2.0 * kPi / 8.0);  // π is not
  EXPECT_DOUBLE_EQ(g.CellVolume(), 2.0 * kPi / 8.0);
}

TEST(GridTest, FlatAndMultiIndexRoundTrip) {
  const Grid g = MakeGrid();
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_EQ(g.FlatIndex(g.MultiIndex(i)), i);
  const Grid::Index idx = g.MultiIndex(2 * 24 + 1 * 8 + 5);
  EXPECT_EQ(idx[0], 2);
  EXPECT_EQ(idx[1], 1);
  EXPECT_EQ(idx[2], 5);
  const Grid::Point x = g.NodeCoordinates(2 * 24 + 1 * 8 + 5);
  EXPECT_DOUBLE_EQ(x[0], 1.0);
  EXPECT_DOUBLE_EQ(x[1], 1.0);
  EXPECT_DOUBLE_EQ(x[2], -kPi + 5 * 2.0 * kPi / 8.0);
}

TEST(GridTest, InterpolationIsExactForMultilinearFunctions) {
  const Grid g({{-1.0, 3.0, 5, BoundaryKind::kExtrapolate}, {0.0, 2.0, 3, BoundaryKind::kExtrapolate}});
  auto f = [](const Grid::Point& x) { return 1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[0] * x[1]; };
  const std::vector<double> v = g.Sample(f);
  for (const Grid::Point& x : {Grid::Point{0.3, 1.7}, Grid::Point{-1.0, 0.0}, Grid::Point{3.0, 2.0},
                               Grid::Point{2.99, 0.01}}) {
    EXPECT_CLOSE(g.Interpolate(v, x), f(x), kRoundoffTolerance);
  }
  // Off the grid: extrapolation continues the edge cell's bilinear formula, which is f itself.
  const Grid::Point out{4.0, -1.0};
  EXPECT_CLOSE(g.Interpolate(v, out, OffGrid::kExtrapolate), f(out), kRoundoffTolerance);
  EXPECT_CLOSE(g.Interpolate(v, out, OffGrid::kClamp), f(Grid::Point{3.0, 0.0}), kRoundoffTolerance);
  EXPECT_TRUE(std::isnan(g.Interpolate(v, out, OffGrid::kNaN)));
}

TEST(GridTest, PeriodicInterpolationWrapsModuloThePeriod) {
  const Grid g({{-kPi, kPi, 8, BoundaryKind::kPeriodic}});
  const std::vector<double> v = g.Sample([](const Grid::Point& x) { return x[0]; });
  const double h = 2.0 * kPi / 8.0;
  // Between the last node (π − h) and the first (−π ≡ π) the interpolant runs from π − h to −π.
  const double mid = kPi - h / 2.0;
  EXPECT_CLOSE(g.Interpolate(v, {mid}), 0.5 * ((kPi - h) + (-kPi)), kRoundoffTolerance);
  // Any multiple of the period gives the same value.
  for (double shift : {-4.0 * kPi, -2.0 * kPi, 2.0 * kPi, 6.0 * kPi}) {
    EXPECT_CLOSE(g.Interpolate(v, {0.3 + shift}), g.Interpolate(v, {0.3}), 1e-9);
  }
  EXPECT_CLOSE(g.Interpolate(v, {0.3}), 0.3, kRoundoffTolerance);
}

TEST(GridTest, InvalidAxesThrowAndIsValidNamesTheField) {
  std::string error;
  GridAxis bad{1.0, 1.0, 5, BoundaryKind::kExtrapolate};
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("max must be > min"), std::string::npos) << error;
  GridAxis few{0.0, 1.0, 1, BoundaryKind::kPeriodic};
  EXPECT_FALSE(few.IsValid(&error));
  EXPECT_NE(error.find("nodes = 1"), std::string::npos) << error;
  EXPECT_THROW(Grid({bad}), std::invalid_argument);
  EXPECT_THROW(Grid(std::vector<GridAxis>{}), std::invalid_argument);
  EXPECT_THROW(Grid(std::vector<GridAxis>(6, GridAxis{})), std::invalid_argument);
}

TEST(GridTest, EnumStringRoundTrips) {
  for (BoundaryKind k : {BoundaryKind::kPeriodic, BoundaryKind::kExtrapolate}) {
    BoundaryKind back = BoundaryKind::kPeriodic;
    ASSERT_TRUE(StringToBoundaryKind(BoundaryKindToString(k), &back));
    EXPECT_EQ(back, k);
  }
  for (OffGrid o : {OffGrid::kExtrapolate, OffGrid::kClamp, OffGrid::kNaN}) {
    OffGrid back = OffGrid::kExtrapolate;
    ASSERT_TRUE(StringToOffGrid(OffGridToString(o), &back));
    EXPECT_EQ(back, o);
  }
  BoundaryKind k = BoundaryKind::kPeriodic;
  EXPECT_FALSE(StringToBoundaryKind("reflect", &k));
  EXPECT_EQ(k, BoundaryKind::kPeriodic);
}

}  // namespace
}  // namespace pkbarrier::levelset
