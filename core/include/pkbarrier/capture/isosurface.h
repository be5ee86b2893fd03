// The zero isosurface {V = 0} of a value on a 3-D grid, as a triangle mesh (issue 4: the
// capture region's boundary for the dashboard's 3-D panel).
//
// Method: marching tetrahedra. Every grid cell is split into the six tetrahedra of its
// Kuhn (Freudenthal) triangulation — the paths from corner (0,0,0) to (1,1,1) along the
// three axes in each of the 3! orders. Neighbouring cells then share the triangulation of
// their common face, so the mesh has no cracks. In each tetrahedron V is linear; the
// surface crosses every edge whose ends have opposite signs (V ≤ 0 counts as inside) at the
// root of the linear interpolant, giving one triangle (1 or 3 vertices inside) or two (2).
// Crossing points on a shared edge are one vertex. Triangles are oriented with their normal
// (right-hand rule) pointing out of {V ≤ 0}. A periodic dimension gets its wrap-around
// cells, whose far nodes take the coordinate min + period (so a closed surface stays closed).
// `stride` > 1 builds the mesh on every stride-th node (a coarser, smaller mesh).
//
// Units: vertices are in the grid's coordinates. Thread-safety: reentrant.
#ifndef PKBARRIER_CAPTURE_ISOSURFACE_H_
#define PKBARRIER_CAPTURE_ISOSURFACE_H_

#include <array>
#include <vector>

#include "pkbarrier/levelset/grid.h"

namespace pkbarrier::capture {

struct TriangleMesh {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<int, 3>> triangles;  // indices into vertices
};

// Throws std::invalid_argument unless grid.dims() == 3, values.size() == grid.size() and
// stride ≥ 1.
TriangleMesh ZeroIsosurface(const levelset::Grid& grid, const std::vector<double>& values, int stride = 1);

}  // namespace pkbarrier::capture

#endif  // PKBARRIER_CAPTURE_ISOSURFACE_H_
