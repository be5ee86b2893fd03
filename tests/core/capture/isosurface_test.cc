// Marching tetrahedra (isosurface.h) on shapes with known surfaces.
#include <cmath>
#include <map>
#include <utility>

#include <gtest/gtest.h>

#include "pkbarrier/capture/isosurface.h"
#include "test_util.h"

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Every edge of a closed, consistently oriented mesh appears once in each direction.
void ExpectClosedAndOriented(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    if (count != 1 || directed.count({edge.second, edge.first}) == 0) ++bad;
  }
  EXPECT_EQ(bad, 0) << "edges not shared by exactly two oppositely oriented triangles";
}

// (1/6) Σ v0 · (v1 × v2): the enclosed volume of a closed mesh with outward normals.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    volume += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return volume / 6.0;
}

TEST(IsosurfaceTest, SphereIsClosedOrientedAndOnTheSphere) {
  const double radius = 0.7;  // nodes such as (0.7, 0, 0) lie exactly on it: V = 0 there
  const levelset::Grid grid({{-1.0, 1.0, 41, levelset::BoundaryKind::kExtrapolate},
                             {-1.0, 1.0, 41, levelset::BoundaryKind::kExtrapolate},
                             {-1.0, 1.0, 41, levelset::BoundaryKind::kExtrapolate}});
  const std::vector<double> v =
      grid.Sample([&](const levelset::Grid::Point& x) { return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - radius; });
  const TriangleMesh mesh = ZeroIsosurface(grid, v);
  ASSERT_GT(mesh.triangles.size(), 1000u);
  ExpectClosedAndOriented(mesh);
  // Vertices are roots of the linear interpolant of a distance function along grid edges:
  // off the sphere by at most O(h²/R), h = 0.05.
  const double h = grid.spacing(0);
  for (const auto& p : mesh.vertices) EXPECT_CLOSE(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]), radius, h * h / radius);
  // The enclosed volume: a chordal approximation, within 2% at 28 cells per diameter.
  EXPECT_CLOSE(SignedVolume(mesh), 4.0 / 3.0 * kPi * radius * radius * radius, 0.02 * 4.0 / 3.0 * kPi * radius * radius * radius);
  // A coarser mesh from every other node is smaller and still closed.
  const TriangleMesh coarse = ZeroIsosurface(grid, v, 2);
  EXPECT_LT(coarse.triangles.size(), mesh.triangles.size() / 3);
  ExpectClosedAndOriented(coarse);
}

TEST(IsosurfaceTest, PeriodicDimensionClosesThroughTheWrapCells) {
  // A tube around the ψ axis, all headings captured: closed only with the wrap cells.
  const levelset::Grid grid({{-1.0, 1.0, 21, levelset::BoundaryKind::kExtrapolate},
                             {-1.0, 1.0, 21, levelset::BoundaryKind::kExtrapolate},
                             {-kPi, kPi, 24, levelset::BoundaryKind::kPeriodic}});
  const double radius = 0.4637;  // no node exactly on the surface (coincident vertices would merge below)
  const std::vector<double> v = grid.Sample([&](const levelset::Grid::Point& x) {
    return std::hypot(x[0] - 0.1234 * std::cos(x[2]), x[1]) - radius;  // wobbles with ψ
  });
  const TriangleMesh mesh = ZeroIsosurface(grid, v);
  ASSERT_FALSE(mesh.triangles.empty());
  // Closed as a torus in (x, y, ψ mod 2π): identify the wrap vertices at ψ = π with ψ = −π.
  TriangleMesh wrapped = mesh;
  std::map<std::array<long, 3>, int> canonical;
  std::vector<int> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    auto p = mesh.vertices[i];
    double psi = p[2];
    if (psi > kPi - 1e-9) psi -= 2.0 * kPi;
    const std::array<long, 3> key = {std::lround(p[0] * 1e9), std::lround(p[1] * 1e9), std::lround(psi * 1e9)};
    remap[i] = canonical.emplace(key, static_cast<int>(i)).first->second;
  }
  for (auto& t : wrapped.triangles) {
    for (int& i : t) i = remap[static_cast<std::size_t>(i)];
  }
  ExpectClosedAndOriented(wrapped);
  for (const auto& p : mesh.vertices) {
    EXPECT_GE(p[2], -kPi - 1e-12);
    EXPECT_LE(p[2], kPi + 1e-12);
  }
}

TEST(IsosurfaceTest, RejectsBadArguments) {
  const levelset::Grid grid({{0.0, 1.0, 5, levelset::BoundaryKind::kExtrapolate},
                             {0.0, 1.0, 5, levelset::BoundaryKind::kExtrapolate}});
  EXPECT_THROW(ZeroIsosurface(grid, std::vector<double>(25, 1.0)), std::invalid_argument);
  const levelset::Grid grid3({{0.0, 1.0, 5, levelset::BoundaryKind::kExtrapolate},
                              {0.0, 1.0, 5, levelset::BoundaryKind::kExtrapolate},
                              {0.0, 1.0, 5, levelset::BoundaryKind::kExtrapolate}});
  EXPECT_THROW(ZeroIsosurface(grid3, std::vector<double>(7, 1.0)), std::invalid_argument);
  EXPECT_THROW(ZeroIsosurface(grid3, std::vector<double>(125, 1.0), 0), std::invalid_argument);
  EXPECT_TRUE(ZeroIsosurface(grid3, std::vector<double>(125, 1.0)).triangles.empty());
}

}  // namespace
}  // namespace pkbarrier::capture
