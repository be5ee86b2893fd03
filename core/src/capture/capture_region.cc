#include "pkbarrier/capture/capture_region.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace pkbarrier::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kX = 0, kY = 1, kPsi = 2;

// The root of the linear interpolant between (a, fa) and (b, fb), fa and fb of opposite sign.
double LinearRoot(double a, double fa, double b, double fb) {
  if (fa == fb) return 0.5 * (a + b);
  return a + (b - a) * fa / (fa - fb);
}

}  // namespace

levelset::CvGameParameters LevelSetGame(const CvGame& game) {
  levelset::CvGameParameters p;
  p.pursuer_speed = game.pursuer_speed_ft_s;
  p.evader_speed = game.evader_speed_ft_s;
  p.pursuer_max_turn = game.PursuerMaxTurnRate();
  p.evader_max_turn = game.EvaderMaxTurnRate();
  return p;
}

bool CaptureGridSpec::IsValid(std::string* error) const {
  std::ostringstream os;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(x_min_ft) && finite(x_max_ft) && x_min_ft < x_max_ft)) {
    os << "x range [" << x_min_ft << ", " << x_max_ft << "] must be finite with min < max";
  } else if (!(finite(y_min_ft) && finite(y_max_ft) && y_min_ft < y_max_ft)) {
    os << "y range [" << y_min_ft << ", " << y_max_ft << "] must be finite with min < max";
  } else if (x_nodes < 5 || y_nodes < 5 || psi_nodes < 5) {
    os << "every dimension needs >= 5 nodes (the widest scheme's stencil), got " << x_nodes << "x" << y_nodes << "x"
       << psi_nodes;
  } else if (!psi_periodic && !(psi_min_rad >= -kPi && psi_max_rad <= kPi && psi_min_rad < 0.0 && psi_max_rad > 0.0)) {
    os << "psi range [" << psi_min_rad << ", " << psi_max_rad << "] must lie within [-pi, pi] and contain 0";
  }
  if (os.tellp() == 0) return true;
  if (error) *error = os.str();
  return false;
}

levelset::Grid CaptureGridSpec::MakeGrid() const {
  using levelset::BoundaryKind;
  return levelset::Grid({{x_min_ft, x_max_ft, x_nodes, BoundaryKind::kExtrapolate},
                         {y_min_ft, y_max_ft, y_nodes, BoundaryKind::kExtrapolate},
                         psi_periodic ? levelset::GridAxis{-kPi, kPi, psi_nodes, BoundaryKind::kPeriodic}
                                      : levelset::GridAxis{psi_min_rad, psi_max_rad, psi_nodes,
                                                           BoundaryKind::kExtrapolate}});
}

double CaptureRegion::ValueAt(double x_ft, double y_ft, double psi_rad) const {
  return grid.Interpolate(values, {x_ft, y_ft, psi_rad}, levelset::OffGrid::kClamp);
}

bool CaptureRegion::InGrid(double x_ft, double y_ft, double psi_rad) const {
  const levelset::GridAxis& ax = grid.axis(kX);
  const levelset::GridAxis& ay = grid.axis(kY);
  const levelset::GridAxis& ap = grid.axis(kPsi);
  if (!(x_ft >= ax.min && x_ft <= ax.max && y_ft >= ay.min && y_ft <= ay.max)) return false;
  return HeadingOnAxis(ap, psi_rad);
}

void CaptureRegion::GradientAt(double x_ft, double y_ft, double psi_rad, double gradient[3]) const {
  CentralDifferenceGradient(grid, values, {x_ft, y_ft, psi_rad}, gradient);
}

void CentralDifferenceGradient(const levelset::Grid& grid, const std::vector<double>& values,
                               const levelset::Grid::Point& x, double* gradient) {
  for (int d = 0; d < grid.dims(); ++d) {
    const double h = grid.spacing(d);
    levelset::Grid::Point plus = x, minus = x;
    plus[d] += h;
    minus[d] -= h;
    gradient[d] = (grid.Interpolate(values, plus, levelset::OffGrid::kClamp) -
                   grid.Interpolate(values, minus, levelset::OffGrid::kClamp)) /
                  (2.0 * h);
  }
}

double CaptureRegion::CaptureVolume() const {
  return static_cast<double>(levelset::CountNonPositive(values)) * grid.CellVolume();
}

bool CaptureRegion::NearBoundary(double x_ft, double y_ft, double psi_rad, int cells) const {
  return OtherSignNear(grid, values, {x_ft, y_ft, WrapAngle(psi_rad)}, ValueAt(x_ft, y_ft, psi_rad) <= 0.0, cells);
}

bool OtherSignNear(const levelset::Grid& grid, const std::vector<double>& values, const levelset::Grid::Point& x,
                   bool inside, int cells) {
  const int dims = grid.dims();
  levelset::Grid::Index nearest{}, offset{}, idx{};
  for (int d = 0; d < dims; ++d) {
    const levelset::GridAxis& a = grid.axis(d);
    const int i = static_cast<int>(std::lround((x[d] - a.min) / grid.spacing(d)));
    nearest[d] = a.boundary == levelset::BoundaryKind::kPeriodic ? ((i % a.nodes) + a.nodes) % a.nodes
                                                                  : std::clamp(i, 0, a.nodes - 1);
    offset[d] = -cells;
  }
  while (true) {
    bool on_grid = true;
    for (int d = 0; d < dims; ++d) {
      const levelset::GridAxis& a = grid.axis(d);
      int i = nearest[d] + offset[d];
      if (a.boundary == levelset::BoundaryKind::kPeriodic) {
        i = ((i % a.nodes) + a.nodes) % a.nodes;
      } else if (i < 0 || i >= a.nodes) {
        on_grid = false;
      }
      idx[d] = i;
    }
    if (on_grid && (values[grid.FlatIndex(idx)] <= 0.0) != inside) return true;
    int d = dims - 1;  // next offset, odometer order
    while (d >= 0 && offset[d] == cells) offset[d--] = -cells;
    if (d < 0) return false;
    ++offset[d];
  }
}

bool HeadingOnAxis(const levelset::GridAxis& axis, double psi_rad) {
  if (axis.boundary == levelset::BoundaryKind::kPeriodic) return std::isfinite(psi_rad);
  const double wrapped = WrapAngle(psi_rad);
  return wrapped >= axis.min && wrapped <= axis.max;
}

CaptureRegion ComputeCaptureRegion(const levelset::CvGameParameters& game, const CaptureTarget& target,
                                   const CaptureGridSpec& spec, const levelset::LevelSetOptions& solver,
                                   const RunContext& context) {
  std::string error;
  if (!spec.IsValid(&error)) throw std::invalid_argument("ComputeCaptureRegion: grid: " + error);
  if (!target.IsValid(&error)) throw std::invalid_argument("ComputeCaptureRegion: target: " + error);
  CaptureRegion region;
  region.game = game;
  region.target = target;
  region.grid = spec.MakeGrid();
  region.values = region.grid.Sample(
      [&target](const levelset::Grid::Point& x) { return target.Evaluate(x[kX], x[kY], x[kPsi]); });
  const levelset::CvGameHamiltonian hamiltonian(game);
  region.summary = levelset::SolveReachableTube(region.grid, hamiltonian, solver, context, &region.values);
  return region;
}

std::vector<GridEdgeReach> CaptureSetAtGridEdges(const levelset::Grid& grid, const std::vector<double>& values) {
  if (values.size() != grid.size()) throw std::invalid_argument("CaptureSetAtGridEdges: values do not fit the grid");
  std::array<bool, levelset::Grid::kMaxDims> lower{}, upper{};
  for (std::size_t flat = 0; flat < values.size(); ++flat) {
    if (!(values[flat] <= 0.0)) continue;
    const levelset::Grid::Index idx = grid.MultiIndex(flat);
    for (int d = 0; d < grid.dims(); ++d) {
      if (grid.axis(d).boundary == levelset::BoundaryKind::kPeriodic) continue;
      if (idx[static_cast<std::size_t>(d)] == 0) lower[static_cast<std::size_t>(d)] = true;
      if (idx[static_cast<std::size_t>(d)] == grid.nodes(d) - 1) upper[static_cast<std::size_t>(d)] = true;
    }
  }
  std::vector<GridEdgeReach> out;
  for (int d = 0; d < grid.dims(); ++d) {
    if (lower[static_cast<std::size_t>(d)]) out.push_back({d, false});
    if (upper[static_cast<std::size_t>(d)]) out.push_back({d, true});
  }
  return out;
}

PAxisCapture PAxisInterval(const CaptureRegion& region) {
  PAxisCapture out;
  const levelset::Grid& g = region.grid;
  const int nx = g.nodes(kX);
  const double offset = region.target.POffsetFt();
  std::vector<double> axis(static_cast<std::size_t>(nx));
  for (int i = 0; i < nx; ++i) axis[static_cast<std::size_t>(i)] = region.ValueAt(g.Coordinate(kX, i), 0.0, 0.0);
  // Runs of captured nodes; pick the one holding the target's centre (X = −offset), else the longest.
  const double centre_x = -offset;
  int best_lo = -1, best_hi = -1;
  bool best_has_centre = false;
  for (int i = 0; i < nx;) {
    if (axis[static_cast<std::size_t>(i)] > 0.0) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < nx && axis[static_cast<std::size_t>(j + 1)] <= 0.0) ++j;
    const bool has_centre =
        g.Coordinate(kX, i) - 0.5 * g.spacing(kX) <= centre_x && centre_x <= g.Coordinate(kX, j) + 0.5 * g.spacing(kX);
    if (best_lo < 0 || (has_centre && !best_has_centre) ||
        (has_centre == best_has_centre && j - i > best_hi - best_lo)) {
      best_lo = i;
      best_hi = j;
      best_has_centre = has_centre;
    }
    i = j + 1;
  }
  if (best_lo < 0) return out;
  out.found = true;
  auto x_at = [&g](int i) { return g.Coordinate(kX, i); };
  auto f_at = [&axis](int i) { return axis[static_cast<std::size_t>(i)]; };
  out.rear_at_grid_edge = best_lo == 0;
  out.front_at_grid_edge = best_hi == nx - 1;
  const double rear_x = best_lo == 0 ? x_at(0) : LinearRoot(x_at(best_lo - 1), f_at(best_lo - 1), x_at(best_lo), f_at(best_lo));
  const double front_x =
      best_hi == nx - 1 ? x_at(nx - 1) : LinearRoot(x_at(best_hi), f_at(best_hi), x_at(best_hi + 1), f_at(best_hi + 1));
  out.rear_p_ft = rear_x + offset;
  out.front_p_ft = front_x + offset;

  // The heading band: from ψ = 0 outwards over the ψ nodes until V > 0, on q = 0.
  const levelset::GridAxis& ap = g.axis(kPsi);
  const bool periodic = ap.boundary == levelset::BoundaryKind::kPeriodic;
  const int np = g.nodes(kPsi);
  const double dpsi = g.spacing(kPsi);
  for (int i = best_lo; i <= best_hi; ++i) {
    const double x = x_at(i), f0 = f_at(i);
    HeadingBandSample s;
    s.p_ft = x + offset;
    for (int direction : {-1, +1}) {
      // ψ nodes beyond 0 in this direction: the first is ψ = 0 itself if 0 is a node.
      const double first = direction > 0 ? std::ceil((0.0 - ap.min) / dpsi + 1e-12) : std::floor((0.0 - ap.min) / dpsi - 1e-12);
      double prev_psi = 0.0, prev_f = f0, edge = direction > 0 ? (periodic ? kPi : ap.max) : (periodic ? -kPi : ap.min);
      bool closed = false;
      for (int step = 0; step < np; ++step) {
        const int k = static_cast<int>(first) + direction * step;
        const double psi = ap.min + k * dpsi;
        if (direction > 0 ? psi > edge + 1e-12 : psi < edge - 1e-12) break;
        const double f = region.ValueAt(x, 0.0, psi);
        if (f > 0.0) {
          edge = LinearRoot(prev_psi, prev_f, psi, f);
          closed = true;
          break;
        }
        prev_psi = psi;
        prev_f = f;
      }
      if (!closed && !periodic) edge = direction > 0 ? ap.max : ap.min;
      (direction > 0 ? s.heading_max_rad : s.heading_min_rad) = edge;
    }
    out.heading_band.push_back(s);
  }
  return out;
}

namespace {

// The table over the X nodes (columns, as p = X + offset) and the nodes of `row_dimension`
// (rows), with value(i_x, i_row).
template <typename ValueFn>
Slice2d Table(const CaptureRegion& region, int row_dimension, ValueFn value) {
  const levelset::Grid& g = region.grid;
  Slice2d s;
  const double offset = region.target.POffsetFt();
  for (int i = 0; i < g.nodes(kX); ++i) s.columns.push_back(g.Coordinate(kX, i) + offset);
  for (int r = 0; r < g.nodes(row_dimension); ++r) s.rows.push_back(g.Coordinate(row_dimension, r));
  s.value.reserve(s.columns.size() * s.rows.size());
  for (int r = 0; r < g.nodes(row_dimension); ++r) {
    for (int i = 0; i < g.nodes(kX); ++i) s.value.push_back(value(i, r));
  }
  return s;
}

}  // namespace

Slice2d QZeroSlice(const CaptureRegion& region) {
  const levelset::Grid& g = region.grid;
  return Table(region, kPsi, [&](int i, int k) { return region.ValueAt(g.Coordinate(kX, i), 0.0, g.Coordinate(kPsi, k)); });
}

Slice2d PsiSlice(const CaptureRegion& region, double psi_rad) {
  const levelset::Grid& g = region.grid;
  return Table(region, kY, [&](int i, int j) { return region.ValueAt(g.Coordinate(kX, i), g.Coordinate(kY, j), psi_rad); });
}

Slice2d Projection(const CaptureRegion& region) {
  const levelset::Grid& g = region.grid;
  return Table(region, kY, [&](int i, int j) {
    const std::size_t base = g.FlatIndex({i, j, 0});
    double lowest = region.values[base];
    for (int k = 1; k < g.nodes(kPsi); ++k) lowest = std::min(lowest, region.values[base + static_cast<std::size_t>(k)]);
    return lowest;
  });
}

}  // namespace pkbarrier::capture
