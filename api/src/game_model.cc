// The model-independent level-set pieces (game_model.h).
#include "pkbarrier/api/game_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "pkbarrier/api/errors.h"

namespace pkbarrier::api {

std::shared_ptr<const GameModel> MakeGameModel(const GameRequest& game, AircraftModel pursuer, AircraftModel evader) {
  std::shared_ptr<const GameModel> model;
  switch (game.model) {
    case VelocityModel::kConstant: model = MakeConstantVelocityModel(game, std::move(pursuer), std::move(evader)); break;
    case VelocityModel::kVariable: model = MakeVariableVelocityModel(game, std::move(pursuer), std::move(evader)); break;
  }
  CountGameResolution();
  return model;
}

double LevelSetRate(const levelset::Hamiltonian& hamiltonian, const levelset::Grid& grid, int x_axis, int y_axis) {
  const int dims = grid.dims();
  levelset::Grid::Index fixed{};  // the farthest node of X and Y
  for (int d : {x_axis, y_axis}) {
    const int last = grid.nodes(d) - 1;
    fixed[static_cast<std::size_t>(d)] = std::abs(grid.Coordinate(d, last)) > std::abs(grid.Coordinate(d, 0)) ? last : 0;
  }
  levelset::Grid::Index idx = fixed;
  double x[levelset::Grid::kMaxDims] = {}, alpha[levelset::Grid::kMaxDims] = {}, most[levelset::Grid::kMaxDims] = {};
  const double p[levelset::Grid::kMaxDims] = {};  // the games' bounds ignore the gradient box
  while (true) {
    for (int d = 0; d < dims; ++d) x[d] = grid.Coordinate(d, idx[static_cast<std::size_t>(d)]);
    hamiltonian.PartialMaxMagnitudes(x, p, p, alpha);
    for (int d = 0; d < dims; ++d) most[d] = std::max(most[d], std::abs(alpha[d]));
    int d = dims - 1;  // the next node of the axes other than X and Y (odometer order)
    for (; d >= 0; --d) {
      if (d == x_axis || d == y_axis) continue;
      auto& i = idx[static_cast<std::size_t>(d)];
      if (++i < grid.nodes(d)) break;
      i = 0;
    }
    if (d < 0) break;
  }
  double rate = 0.0;
  for (int d = 0; d < dims; ++d) rate += most[d] / grid.spacing(d);
  return rate;
}

capture::CaptureTarget ResolveCaptureTarget(const GameRequest& g, const CaptureComputationRequest& computation) {
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  capture::CaptureTarget t;
  t.shape = g.target.shape;
  t.radius_ft = g.target.radius_ft;
  t.contour.model = g.target.contour_model;
  t.contour.semi_minor_ft = g.target.SemiMinorFt();
  t.boresight_tolerance_rad = g.target.boresight_tolerance_deg * kDegree;
  t.angle_scale_ft = computation.angle_scale_ft_per_rad;
  std::string error;
  if (!t.IsValid(&error)) throw InternalError("resolved capture target is invalid: " + error);
  return t;
}

}  // namespace pkbarrier::api
