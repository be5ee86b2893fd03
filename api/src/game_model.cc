// The model-independent level-set pieces (game_model.h).
#include "pkbarrier/api/game_model.h"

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
