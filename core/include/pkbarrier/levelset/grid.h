// A uniform Cartesian grid of 1..kMaxDims dimensions for the level-set solver (issue 4).
//
// Values live in a flat, row-major std::vector<double> (the last dimension varies fastest):
// flat = Σ_d idx[d]·stride(d), stride(dims−1) = 1. Each dimension has its own boundary kind:
//   - kPeriodic: nodes x_i = min + i·(max − min)/nodes, i = 0..nodes−1; the max endpoint is
//     excluded (it is the same point as min). E.g. ψ on [−π, π) or [0, 2π).
//   - kExtrapolate: nodes x_i = min + i·(max − min)/(nodes − 1); both endpoints are nodes.
//     Ghost values beyond the edge are extrapolated linearly (derivatives.h).
// Units are the caller's (ft, rad, s…); a dimension's spacing is in its own unit.
//
// Thread-safety: immutable after construction; all const methods may be called concurrently.
#ifndef PKBARRIER_LEVELSET_GRID_H_
#define PKBARRIER_LEVELSET_GRID_H_

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pkbarrier::levelset {

enum class BoundaryKind {
  kPeriodic,     // wrap around; the max endpoint is excluded from the nodes
  kExtrapolate,  // linear extrapolation beyond the edge nodes (both endpoints are nodes)
};
const char* BoundaryKindToString(BoundaryKind kind);  // "periodic", "extrapolate"
// Returns false (and leaves *kind unchanged) for an unknown name.
bool StringToBoundaryKind(const std::string& name, BoundaryKind* kind);

// One dimension of the grid.
struct GridAxis {
  double min = 0.0;  // first node
  double max = 1.0;  // last node (extrapolate) or min + period (periodic, not a node)
  int nodes = 2;     // ≥ 2; the derivative schemes need ≥ their ghost width + 1 (WENO5: 4)
  BoundaryKind boundary = BoundaryKind::kExtrapolate;

  // min < max (both finite); nodes ≥ 2. Names the field, its value and the rule.
  bool IsValid(std::string* error) const;
};

// What Interpolate does at a point outside a non-periodic dimension's [min, max].
enum class OffGrid {
  kExtrapolate,  // extend the edge cell's multilinear formula (linear extrapolation)
  kClamp,        // use the nearest point of the grid box
  kNaN,          // return NaN (as hj_reachability does)
};
const char* OffGridToString(OffGrid off_grid);  // "extrapolate", "clamp", "nan"
bool StringToOffGrid(const std::string& name, OffGrid* off_grid);

class Grid {
 public:
  static constexpr int kMaxDims = 5;
  using Index = std::array<int, kMaxDims>;
  using Point = std::array<double, kMaxDims>;

  // Throws std::invalid_argument for 0 or more than kMaxDims axes, an invalid axis, or more
  // than 2^31 nodes in all.
  explicit Grid(std::vector<GridAxis> axes);

  int dims() const { return static_cast<int>(axes_.size()); }
  const GridAxis& axis(int d) const { return axes_[static_cast<std::size_t>(d)]; }
  int nodes(int d) const { return axis(d).nodes; }
  // Node spacing of dimension d, in its unit: period/nodes (periodic), (max−min)/(nodes−1).
  double spacing(int d) const { return spacing_[static_cast<std::size_t>(d)]; }
  // Flat-index step of dimension d (row-major: the last dimension has stride 1).
  std::size_t stride(int d) const { return stride_[static_cast<std::size_t>(d)]; }
  // Total number of nodes.
  std::size_t size() const { return size_; }
  // Product of the spacings (e.g. ft²·rad): the measure of one node's cell.
  double CellVolume() const;

  // Coordinate of node i (0 ≤ i < nodes(d)) along dimension d.
  double Coordinate(int d, int i) const { return axis(d).min + i * spacing(d); }
  std::size_t FlatIndex(const Index& idx) const;
  Index MultiIndex(std::size_t flat) const;
  // Coordinates of a node; entries ≥ dims() are 0.
  Point NodeCoordinates(std::size_t flat) const;

  // f evaluated at every node, in flat order (e.g. the target function l(x)).
  std::vector<double> Sample(const std::function<double(const Point&)>& f) const;

  // Multilinear interpolation of `values` (size() entries) at x (dims() entries used).
  // Periodic dimensions take x modulo the period (any real x is on the grid); the others
  // follow `off_grid`. Throws std::invalid_argument if values.size() != size().
  double Interpolate(const std::vector<double>& values, const Point& x,
                     OffGrid off_grid = OffGrid::kExtrapolate) const;

 private:
  std::vector<GridAxis> axes_;
  std::array<double, kMaxDims> spacing_{};
  std::array<std::size_t, kMaxDims> stride_{};
  std::size_t size_ = 0;
};

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_GRID_H_
