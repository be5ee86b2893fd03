// The air3D set-up the capture tests share (capture_region_test, engagement_test): two
// identical cars (levelset::CvGameParameters' defaults: speeds 5, turn rates 1), a capture
// circle of R = 5 (Merz), on X ∈ [−6, 20], Y ∈ [−10, 10] with ENO2 + RK2 on 2 threads.
#ifndef PKBARRIER_TESTS_CORE_CAPTURE_AIR3D_FIXTURE_H_
#define PKBARRIER_TESTS_CORE_CAPTURE_AIR3D_FIXTURE_H_

#include "pkbarrier/capture/capture_region.h"

namespace pkbarrier::capture {

inline CaptureTarget Air3dTarget() {
  CaptureTarget target;
  target.shape = TargetShape::kCircle;
  target.radius_ft = 5.0;
  return target;
}

// The air3D domain at the given resolution.
inline CaptureGridSpec Air3dGrid(int x_nodes, int y_nodes, int psi_nodes) {
  CaptureGridSpec spec;
  spec.x_min_ft = -6.0;
  spec.x_max_ft = 20.0;
  spec.x_nodes = x_nodes;
  spec.y_min_ft = -10.0;
  spec.y_max_ft = 10.0;
  spec.y_nodes = y_nodes;
  spec.psi_nodes = psi_nodes;
  return spec;
}

// ENO2 + RK2 to `horizon` (s), 2 threads; convergence left at its default.
inline levelset::LevelSetOptions Air3dSolver(double horizon) {
  levelset::LevelSetOptions solver;
  solver.spatial = levelset::SpatialScheme::kEno2;
  solver.time = levelset::TimeScheme::kRk2;
  solver.horizon = horizon;
  solver.threads = 2;
  return solver;
}

}  // namespace pkbarrier::capture

#endif  // PKBARRIER_TESTS_CORE_CAPTURE_AIR3D_FIXTURE_H_
