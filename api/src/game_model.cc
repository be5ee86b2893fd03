// The model-independent level-set pieces (game_model.h).
#include "pkbarrier/api/game_model.h"

#include "pkbarrier/api/errors.h"

namespace pkbarrier::api {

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
