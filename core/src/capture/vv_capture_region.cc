#include "pkbarrier/capture/vv_capture_region.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/levelset/vv_game_hamiltonian.h"

namespace pkbarrier::capture {
namespace {

using levelset::kVvEvaderSpeed;
using levelset::kVvPsi;
using levelset::kVvPursuerSpeed;
using levelset::kVvX;
using levelset::kVvY;

// The grid-order point (V_p, V_e, X, Y, ψ).
levelset::Grid::Point GridPoint(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s) {
  return {vp_ft_s, ve_ft_s, x_ft, y_ft, psi_rad};
}

void SpeedRange(const VvPlayer& player, double min_in, double max_in, double* min_out, double* max_out) {
  *min_out = min_in == 0.0 ? player.aircraft().MinSpeed() : min_in;
  *max_out = max_in == 0.0 ? player.aircraft().MaxSpeed() : max_in;
}

void CheckSpeedRange(const char* who, const AircraftModel& aircraft, double lo, double hi) {
  std::ostringstream os;
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) {
    os << who << " speed range [" << lo << ", " << hi << "] ft/s must be finite with min < max";
  } else if (!(lo >= aircraft.MinSpeed() && hi <= aircraft.MaxSpeed())) {
    os << who << " speed range [" << lo << ", " << hi << "] ft/s must lie in the aircraft's validity box ["
       << aircraft.MinSpeed() << ", " << aircraft.MaxSpeed() << "] (MinSpeed … Mach limit)";
  } else {
    return;
  }
  throw std::invalid_argument("VvCaptureGridSpec: " + os.str());
}

// The node interval [i, i + 1] of extrapolated axis d holding v (clamped to the axis) and the
// weight of node i + 1: exactly 0 when v is node i's coordinate (Grid::Coordinate).
void Bracket(const levelset::Grid& grid, int d, double v, int* i, double* w) {
  const levelset::GridAxis& axis = grid.axis(d);
  const double t = (std::clamp(v, axis.min, axis.max) - axis.min) / grid.spacing(d);
  const int nearest = std::clamp(static_cast<int>(std::lround(t)), 0, axis.nodes - 1);
  if (grid.Coordinate(d, nearest) == v || (nearest == axis.nodes - 1 && v >= axis.max) || (nearest == 0 && v <= axis.min)) {
    *i = std::min(nearest, axis.nodes - 2);
    *w = nearest == *i ? 0.0 : 1.0;
    return;
  }
  *i = std::clamp(static_cast<int>(std::floor(t)), 0, axis.nodes - 2);
  *w = std::clamp(t - *i, 0.0, 1.0);
}

}  // namespace

CaptureGridSpec VvCaptureGridSpec::DefaultPositionHeading() {
  CaptureGridSpec s;  // X [−9000, −1000], Y ±6000: the CV box
  s.x_nodes = 21;     // 400 ft
  s.y_nodes = 31;     // 400 ft
  s.psi_periodic = false;
  s.psi_nodes = 55;  // [−90°, 90°], 3.33° (chosen by docs/VV_CONVERGENCE.md §3)
  return s;
}

bool VvCaptureGridSpec::IsValid(std::string* error) const {
  std::string inner;
  std::ostringstream os;
  auto range = [](double lo, double hi) {
    return std::isfinite(lo) && std::isfinite(hi) && lo >= 0.0 && hi >= 0.0 && (lo == 0.0 || hi == 0.0 || lo < hi);
  };
  if (!position_heading.IsValid(&inner)) {
    os << "position_heading: " << inner;
  } else if (!range(pursuer_speed_min_ft_s, pursuer_speed_max_ft_s)) {
    os << "pursuer speed range [" << pursuer_speed_min_ft_s << ", " << pursuer_speed_max_ft_s
       << "] ft/s must be finite, >= 0 (0 = the aircraft's limit) with min < max";
  } else if (!range(evader_speed_min_ft_s, evader_speed_max_ft_s)) {
    os << "evader speed range [" << evader_speed_min_ft_s << ", " << evader_speed_max_ft_s
       << "] ft/s must be finite, >= 0 (0 = the aircraft's limit) with min < max";
  } else if (pursuer_speed_nodes < 5 || evader_speed_nodes < 5) {
    os << "the speed dimensions need >= 5 nodes (the widest scheme's stencil), got " << pursuer_speed_nodes << "x"
       << evader_speed_nodes;
  }
  if (os.tellp() == 0) return true;
  if (error) *error = os.str();
  return false;
}

void VvCaptureGridSpec::PursuerSpeedRange(const VvGame& game, double* min_ft_s, double* max_ft_s) const {
  SpeedRange(game.pursuer, pursuer_speed_min_ft_s, pursuer_speed_max_ft_s, min_ft_s, max_ft_s);
}

void VvCaptureGridSpec::EvaderSpeedRange(const VvGame& game, double* min_ft_s, double* max_ft_s) const {
  SpeedRange(game.evader, evader_speed_min_ft_s, evader_speed_max_ft_s, min_ft_s, max_ft_s);
}

levelset::Grid VvCaptureGridSpec::MakeGrid(const VvGame& game) const {
  std::string error;
  if (!IsValid(&error)) throw std::invalid_argument("VvCaptureGridSpec: " + error);
  double vp_lo = 0.0, vp_hi = 0.0, ve_lo = 0.0, ve_hi = 0.0;
  PursuerSpeedRange(game, &vp_lo, &vp_hi);
  EvaderSpeedRange(game, &ve_lo, &ve_hi);
  CheckSpeedRange("pursuer", game.pursuer.aircraft(), vp_lo, vp_hi);
  CheckSpeedRange("evader", game.evader.aircraft(), ve_lo, ve_hi);
  const levelset::Grid position = position_heading.MakeGrid();
  using levelset::BoundaryKind;
  return levelset::Grid({{vp_lo, vp_hi, pursuer_speed_nodes, BoundaryKind::kExtrapolate},
                         {ve_lo, ve_hi, evader_speed_nodes, BoundaryKind::kExtrapolate},
                         position.axis(0),
                         position.axis(1),
                         position.axis(2)});
}

double VvCaptureRegion::ValueAt(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s) const {
  return grid.Interpolate(values, GridPoint(x_ft, y_ft, psi_rad, vp_ft_s, ve_ft_s), levelset::OffGrid::kClamp);
}

bool VvCaptureRegion::InGrid(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s) const {
  const levelset::Grid::Point x = GridPoint(x_ft, y_ft, psi_rad, vp_ft_s, ve_ft_s);
  for (int d = 0; d < kVvPsi; ++d) {
    if (!(x[d] >= grid.axis(d).min && x[d] <= grid.axis(d).max)) return false;
  }
  return HeadingOnAxis(grid.axis(kVvPsi), psi_rad);
}

void VvCaptureRegion::GradientAt(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s,
                                 double gradient[5]) const {
  CentralDifferenceGradient(grid, values, GridPoint(x_ft, y_ft, psi_rad, vp_ft_s, ve_ft_s), gradient);
}

CaptureRegion VvCaptureRegion::SliceAtSpeeds(double vp_ft_s, double ve_ft_s) const {
  CaptureRegion slice;
  slice.game.pursuer_speed = vp_ft_s;
  slice.game.evader_speed = ve_ft_s;
  slice.game.pursuer_max_turn = game.gravity_ft_s2 * game.pursuer.MaxTurnControl(vp_ft_s) / vp_ft_s;
  slice.game.evader_max_turn = game.gravity_ft_s2 * game.evader.MaxTurnControl(ve_ft_s) / ve_ft_s;
  slice.target = target;
  slice.grid = levelset::Grid({grid.axis(kVvX), grid.axis(kVvY), grid.axis(kVvPsi)});
  slice.summary = summary;
  int ip = 0, ie = 0;
  double wp = 0.0, we = 0.0;
  Bracket(grid, kVvPursuerSpeed, vp_ft_s, &ip, &wp);
  Bracket(grid, kVvEvaderSpeed, ve_ft_s, &ie, &we);
  const std::size_t block = grid.stride(kVvEvaderSpeed);
  slice.values.assign(block, 0.0);
  // Bilinear in the speeds; terms of weight 0 are skipped, so node speeds copy a block exactly.
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      const double w = (a == 0 ? 1.0 - wp : wp) * (b == 0 ? 1.0 - we : we);
      if (w == 0.0) continue;
      const double* v = values.data() + static_cast<std::size_t>(ip + a) * grid.stride(kVvPursuerSpeed) +
                        static_cast<std::size_t>(ie + b) * block;
      if (w == 1.0) {
        std::copy(v, v + block, slice.values.begin());
      } else {
        for (std::size_t n = 0; n < block; ++n) slice.values[n] += w * v[n];
      }
    }
  }
  return slice;
}

double VvCaptureRegion::CaptureVolume() const {
  return static_cast<double>(levelset::CountNonPositive(values)) * grid.CellVolume();
}

bool VvCaptureRegion::NearBoundary(double x_ft, double y_ft, double psi_rad, double vp_ft_s, double ve_ft_s,
                                   int cells) const {
  const bool inside = ValueAt(x_ft, y_ft, psi_rad, vp_ft_s, ve_ft_s) <= 0.0;
  return OtherSignNear(grid, values, GridPoint(x_ft, y_ft, WrapAngle(psi_rad), vp_ft_s, ve_ft_s), inside, cells);
}

VvCaptureRegion ComputeVvCaptureRegion(const VvGame& game, const CaptureTarget& target, const VvCaptureGridSpec& spec,
                                       const levelset::LevelSetOptions& solver, const RunContext& context) {
  std::string error;
  if (!game.IsValid(&error)) throw std::invalid_argument("ComputeVvCaptureRegion: game: " + error);
  if (!spec.IsValid(&error)) throw std::invalid_argument("ComputeVvCaptureRegion: grid: " + error);
  if (!target.IsValid(&error)) throw std::invalid_argument("ComputeVvCaptureRegion: target: " + error);
  VvCaptureRegion region(game, target, spec.MakeGrid(game));
  // l depends on (X, Y, ψ) only: the CV target on every speed block.
  region.values = region.grid.Sample(
      [&target](const levelset::Grid::Point& x) { return target.Evaluate(x[kVvX], x[kVvY], x[kVvPsi]); });
  const levelset::VvGameHamiltonian hamiltonian(game);
  region.summary = levelset::SolveReachableTube(region.grid, hamiltonian, solver, context, &region.values);
  return region;
}

}  // namespace pkbarrier::capture
