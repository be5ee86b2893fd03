#include "pkbarrier/levelset/grid.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pkbarrier::levelset {

const char* BoundaryKindToString(BoundaryKind kind) {
  switch (kind) {
    case BoundaryKind::kPeriodic: return "periodic";
    case BoundaryKind::kExtrapolate: return "extrapolate";
  }
  return "unknown";
}

bool StringToBoundaryKind(const std::string& name, BoundaryKind* kind) {
  for (BoundaryKind k : {BoundaryKind::kPeriodic, BoundaryKind::kExtrapolate}) {
    if (name == BoundaryKindToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

const char* OffGridToString(OffGrid off_grid) {
  switch (off_grid) {
    case OffGrid::kExtrapolate: return "extrapolate";
    case OffGrid::kClamp: return "clamp";
    case OffGrid::kNaN: return "nan";
  }
  return "unknown";
}

bool StringToOffGrid(const std::string& name, OffGrid* off_grid) {
  for (OffGrid o : {OffGrid::kExtrapolate, OffGrid::kClamp, OffGrid::kNaN}) {
    if (name == OffGridToString(o)) {
      *off_grid = o;
      return true;
    }
  }
  return false;
}

bool GridAxis::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!std::isfinite(min) || !std::isfinite(max)) {
    os << "min and max must be finite (min = " << min << ", max = " << max << ")";
  } else if (!(min < max)) {
    os << "max must be > min (min = " << min << ", max = " << max << ")";
  } else if (nodes < 2) {
    os << "nodes must be >= 2 (nodes = " << nodes << ")";
  } else {
    return true;
  }
  if (error != nullptr) *error = os.str();
  return false;
}

Grid::Grid(std::vector<GridAxis> axes) : axes_(std::move(axes)) {
  if (axes_.empty() || axes_.size() > static_cast<std::size_t>(kMaxDims)) {
    throw std::invalid_argument("Grid: number of dimensions must be in [1, " +
                                std::to_string(kMaxDims) + "] (got " +
                                std::to_string(axes_.size()) + ")");
  }
  double total = 1.0;
  for (std::size_t d = 0; d < axes_.size(); ++d) {
    std::string error;
    if (!axes_[d].IsValid(&error)) {
      throw std::invalid_argument("Grid: axis " + std::to_string(d) + ": " + error);
    }
    const GridAxis& a = axes_[d];
    spacing_[d] = a.boundary == BoundaryKind::kPeriodic ? (a.max - a.min) / a.nodes
                                                        : (a.max - a.min) / (a.nodes - 1);
    total *= a.nodes;
  }
  if (total > static_cast<double>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("Grid: more than 2^31 nodes");
  }
  size_ = 1;
  for (std::size_t d = axes_.size(); d-- > 0;) {
    stride_[d] = size_;
    size_ *= static_cast<std::size_t>(axes_[d].nodes);
  }
}

double Grid::CellVolume() const {
  double v = 1.0;
  for (int d = 0; d < dims(); ++d) v *= spacing(d);
  return v;
}

std::size_t Grid::FlatIndex(const Index& idx) const {
  std::size_t flat = 0;
  for (int d = 0; d < dims(); ++d) flat += static_cast<std::size_t>(idx[static_cast<std::size_t>(d)]) * stride(d);
  return flat;
}

Grid::Index Grid::MultiIndex(std::size_t flat) const {
  Index idx{};
  for (int d = 0; d < dims(); ++d) {
    idx[static_cast<std::size_t>(d)] = static_cast<int>(flat / stride(d));
    flat %= stride(d);
  }
  return idx;
}

Grid::Point Grid::NodeCoordinates(std::size_t flat) const {
  const Index idx = MultiIndex(flat);
  Point x{};
  for (int d = 0; d < dims(); ++d) x[static_cast<std::size_t>(d)] = Coordinate(d, idx[static_cast<std::size_t>(d)]);
  return x;
}

std::vector<double> Grid::Sample(const std::function<double(const Point&)>& f) const {
  std::vector<double> values(size_);
  for (std::size_t i = 0; i < size_; ++i) values[i] = f(NodeCoordinates(i));
  return values;
}

double Grid::Interpolate(const std::vector<double>& values, const Point& x, OffGrid off_grid) const {
  if (values.size() != size_) {
    throw std::invalid_argument("Grid::Interpolate: values.size() = " + std::to_string(values.size()) +
                                " != grid size " + std::to_string(size_));
  }
  // Per dimension: the two bracketing node indices and the weight t of the upper one.
  std::array<int, kMaxDims> lo{}, hi{};
  std::array<double, kMaxDims> t{};
  for (int d = 0; d < dims(); ++d) {
    const std::size_t k = static_cast<std::size_t>(d);
    const GridAxis& a = axis(d);
    const double h = spacing(d);
    if (!std::isfinite(x[k])) return std::numeric_limits<double>::quiet_NaN();
    if (a.boundary == BoundaryKind::kPeriodic) {
      const double period = a.max - a.min;
      double u = std::fmod(x[k] - a.min, period);
      if (u < 0.0) u += period;
      double s = u / h;
      int i = static_cast<int>(std::floor(s));
      if (i >= a.nodes) i = a.nodes - 1;  // u rounded up to the period
      lo[k] = i;
      hi[k] = (i + 1) % a.nodes;
      t[k] = s - i;
    } else {
      double s = (x[k] - a.min) / h;
      if (s < 0.0 || s > a.nodes - 1) {
        if (off_grid == OffGrid::kNaN) return std::numeric_limits<double>::quiet_NaN();
        if (off_grid == OffGrid::kClamp) s = s < 0.0 ? 0.0 : static_cast<double>(a.nodes - 1);
      }
      int i = static_cast<int>(std::floor(s));
      if (i < 0) i = 0;
      if (i > a.nodes - 2) i = a.nodes - 2;
      lo[k] = i;
      hi[k] = i + 1;
      t[k] = s - i;  // outside [0, 1] when extrapolating
    }
  }
  // Sum over the 2^dims corners.
  double sum = 0.0;
  const int corners = 1 << dims();
  for (int c = 0; c < corners; ++c) {
    double w = 1.0;
    std::size_t flat = 0;
    for (int d = 0; d < dims(); ++d) {
      const std::size_t k = static_cast<std::size_t>(d);
      const bool upper = ((c >> d) & 1) != 0;
      w *= upper ? t[k] : 1.0 - t[k];
      flat += static_cast<std::size_t>(upper ? hi[k] : lo[k]) * stride(d);
    }
    sum += w * values[flat];
  }
  return sum;
}

}  // namespace pkbarrier::levelset
