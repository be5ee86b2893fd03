#include "pkbarrier/capture/isosurface.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

namespace pkbarrier::capture {
namespace {

class MeshBuilder {
 public:
  MeshBuilder(const levelset::Grid& grid, const std::vector<double>& values, int stride)
      : grid_(grid), values_(values) {
    // Lattice indices are grid node indices; a periodic dimension's wrap copy of node 0 is
    // index = nodes (one past the last node).
    for (int d = 0; d < 3; ++d) {
      const levelset::GridAxis& a = grid.axis(d);
      periodic_[d] = a.boundary == levelset::BoundaryKind::kPeriodic;
      // Lattice nodes along d: 0, stride, 2·stride, … (the last node always included when not periodic).
      const int n = a.nodes;
      std::vector<int>& nodes = lattice_[d];
      for (int i = 0; i < n; i += stride) nodes.push_back(i);
      if (!periodic_[d] && nodes.back() != n - 1) nodes.push_back(n - 1);
      if (periodic_[d]) nodes.push_back(n);  // the wrap copy of node 0
    }
  }

  TriangleMesh Build() {
    for (std::size_t a = 0; a + 1 < lattice_[0].size(); ++a) {
      for (std::size_t b = 0; b + 1 < lattice_[1].size(); ++b) {
        for (std::size_t c = 0; c + 1 < lattice_[2].size(); ++c) Cell(a, b, c);
      }
    }
    return std::move(mesh_);
  }

 private:
  // Corner (bits of `corner`: bit d set = the upper node along d) of the cell at lattice (a, b, c).
  std::array<int, 3> Corner(std::size_t a, std::size_t b, std::size_t c, int corner) const {
    const std::size_t base[3] = {a, b, c};
    std::array<int, 3> idx{};
    for (int d = 0; d < 3; ++d) idx[d] = lattice_[d][base[d] + ((corner >> d) & 1)];
    return idx;
  }

  double Value(const std::array<int, 3>& idx) const {
    levelset::Grid::Index g{};
    for (int d = 0; d < 3; ++d) g[static_cast<std::size_t>(d)] = idx[d] == grid_.nodes(d) ? 0 : idx[d];
    return values_[grid_.FlatIndex(g)];
  }

  std::array<double, 3> Position(const std::array<int, 3>& idx) const {
    return {grid_.Coordinate(0, idx[0]), grid_.Coordinate(1, idx[1]), grid_.Coordinate(2, idx[2])};
  }

  std::uint64_t Key(const std::array<int, 3>& idx) const {
    // Unique over (nodes + 1)^3 ≤ (2^21)^3: the grid has < 2^31 nodes, so each index < 2^21
    // cannot be assumed in general; use a mixed-radix number in 64 bits.
    const std::uint64_t n1 = static_cast<std::uint64_t>(grid_.nodes(1)) + 1;
    const std::uint64_t n2 = static_cast<std::uint64_t>(grid_.nodes(2)) + 1;
    return (static_cast<std::uint64_t>(idx[0]) * n1 + static_cast<std::uint64_t>(idx[1])) * n2 +
           static_cast<std::uint64_t>(idx[2]);
  }

  // The vertex where V crosses zero on the edge (inside node, outside node).
  int EdgeVertex(const std::array<int, 3>& in, const std::array<int, 3>& out) {
    const std::uint64_t ka = Key(in), kb = Key(out);
    const std::pair<std::uint64_t, std::uint64_t> key = std::minmax(ka, kb);
    auto found = edges_.find(key);
    if (found != edges_.end()) return found->second;
    const double vi = Value(in), vo = Value(out);
    const double t = vi == vo ? 0.5 : vi / (vi - vo);  // vi ≤ 0 < vo
    const std::array<double, 3> pi = Position(in), po = Position(out);
    std::array<double, 3> v{};
    for (int d = 0; d < 3; ++d) v[static_cast<std::size_t>(d)] = pi[static_cast<std::size_t>(d)] + t * (po[static_cast<std::size_t>(d)] - pi[static_cast<std::size_t>(d)]);
    const int id = static_cast<int>(mesh_.vertices.size());
    mesh_.vertices.push_back(v);
    std::array<double, 3> mid{};
    for (int d = 0; d < 3; ++d) mid[static_cast<std::size_t>(d)] = 0.5 * (pi[static_cast<std::size_t>(d)] + po[static_cast<std::size_t>(d)]);
    edge_midpoints_.push_back(mid);
    edges_.emplace(key, id);
    return id;
  }

  // Adds triangle (i, j, k), flipped if needed so its normal points along `outward`. The
  // orientation is decided on the triangle through the midpoints of the same edges: it has
  // the same vertex order, but never degenerates (a crossing exactly at a node, V = 0 there,
  // puts two real vertices at one point and would leave the normal's sign to rounding).
  void Triangle(int i, int j, int k, const std::array<double, 3>& outward) {
    const auto& a = edge_midpoints_[static_cast<std::size_t>(i)];
    const auto& b = edge_midpoints_[static_cast<std::size_t>(j)];
    const auto& c = edge_midpoints_[static_cast<std::size_t>(k)];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double dot = n[0] * outward[0] + n[1] * outward[1] + n[2] * outward[2];
    mesh_.triangles.push_back(dot >= 0.0 ? std::array<int, 3>{i, j, k} : std::array<int, 3>{i, k, j});
  }

  void Tetrahedron(const std::array<std::array<int, 3>, 4>& node) {
    std::array<int, 4> inside{}, outside{};
    int n_in = 0, n_out = 0;
    for (int v = 0; v < 4; ++v) {
      if (Value(node[static_cast<std::size_t>(v)]) <= 0.0) {
        inside[static_cast<std::size_t>(n_in++)] = v;
      } else {
        outside[static_cast<std::size_t>(n_out++)] = v;
      }
    }
    if (n_in == 0 || n_out == 0) return;
    // Outward: from the centroid of the inside nodes to that of the outside ones.
    std::array<double, 3> outward{};
    for (int v = 0; v < 4; ++v) {
      const std::array<double, 3> p = Position(node[static_cast<std::size_t>(v)]);
      const bool in = Value(node[static_cast<std::size_t>(v)]) <= 0.0;
      for (int d = 0; d < 3; ++d) outward[static_cast<std::size_t>(d)] += p[static_cast<std::size_t>(d)] * (in ? -1.0 / n_in : 1.0 / n_out);
    }
    auto edge = [&](int in, int out) {
      return EdgeVertex(node[static_cast<std::size_t>(in)], node[static_cast<std::size_t>(out)]);
    };
    if (n_in == 1) {
      Triangle(edge(inside[0], outside[0]), edge(inside[0], outside[1]), edge(inside[0], outside[2]), outward);
    } else if (n_in == 3) {
      Triangle(edge(inside[0], outside[0]), edge(inside[1], outside[0]), edge(inside[2], outside[0]), outward);
    } else {
      // Two and two: the quad (i0o0, i0o1, i1o1, i1o0) as two triangles.
      const int a = edge(inside[0], outside[0]), b = edge(inside[0], outside[1]);
      const int c = edge(inside[1], outside[1]), d = edge(inside[1], outside[0]);
      Triangle(a, b, c, outward);
      Triangle(a, c, d, outward);
    }
  }

  void Cell(std::size_t a, std::size_t b, std::size_t c) {
    // Quick reject: no sign change among the 8 corners.
    int n_in = 0;
    std::array<std::array<int, 3>, 8> corner{};
    for (int k = 0; k < 8; ++k) {
      corner[static_cast<std::size_t>(k)] = Corner(a, b, c, k);
      if (Value(corner[static_cast<std::size_t>(k)]) <= 0.0) ++n_in;
    }
    if (n_in == 0 || n_in == 8) return;
    static constexpr int kOrders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& order : kOrders) {
      std::array<std::array<int, 3>, 4> tet{};
      int bits = 0;
      tet[0] = corner[0];
      for (int s = 0; s < 3; ++s) {
        bits |= 1 << order[s];
        tet[static_cast<std::size_t>(s + 1)] = corner[static_cast<std::size_t>(bits)];
      }
      Tetrahedron(tet);
    }
  }

  struct PairHash {
    std::size_t operator()(const std::pair<std::uint64_t, std::uint64_t>& p) const {
      return std::hash<std::uint64_t>()(p.first * 0x9E3779B97F4A7C15ULL ^ p.second);
    }
  };

  const levelset::Grid& grid_;
  const std::vector<double>& values_;
  bool periodic_[3] = {false, false, false};
  std::vector<int> lattice_[3];
  std::unordered_map<std::pair<std::uint64_t, std::uint64_t>, int, PairHash> edges_;
  TriangleMesh mesh_;
  std::vector<std::array<double, 3>> edge_midpoints_;  // by vertex id
};

}  // namespace

TriangleMesh ZeroIsosurface(const levelset::Grid& grid, const std::vector<double>& values, int stride) {
  if (grid.dims() != 3) throw std::invalid_argument("ZeroIsosurface: the grid must have 3 dimensions");
  if (values.size() != grid.size()) throw std::invalid_argument("ZeroIsosurface: values.size() != grid.size()");
  if (stride < 1) throw std::invalid_argument("ZeroIsosurface: stride must be >= 1");
  return MeshBuilder(grid, values, stride).Build();
}

}  // namespace pkbarrier::capture
