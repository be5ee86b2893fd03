// The file writers behind api/exports.h: NetCDF-4 of a value function (netcdf_export.cc)
// and PLY / legacy VTK of a triangle mesh (mesh_export.cc). They take checked inputs (the
// document's kind and status were checked by exports.cc) and throw InternalError on
// anything that does not fit. Reentrant; the NetCDF writer serialises its netCDF calls.
#ifndef PKBARRIER_API_SRC_EXPORT_WRITERS_H_
#define PKBARRIER_API_SRC_EXPORT_WRITERS_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/intermediates.h"

namespace pkbarrier::api::exports {

// The NetCDF-4 file of `value_function` (set: a CaptureRegion or a VvCaptureRegion) with the
// metadata of its result `document` (an ok capture_region document) and `hash`.
std::string WriteNetcdf(const nlohmann::json& document, const std::string& hash,
                        const ValueFunctionIntermediate& value_function);

// A triangle mesh as the document's isosurface has it: vertices [p_ft, q_ft, psi_rad],
// triangles as vertex indices.
struct Mesh {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<std::int32_t, 3>> triangles;
};
// The document's `isosurface` block as a Mesh; throws InternalError when it is malformed
// (not numbers, an index out of range).
Mesh MeshOf(const nlohmann::json& isosurface);

// What the mesh files say of themselves (their comment lines / title).
struct MeshInfo {
  std::string hash;  // the result's
  std::string model;  // "constant_velocity", "variable_velocity"
};
// Binary little-endian PLY 1.0: vertex x, y, z as float64 (p_ft, q_ft, psi_rad), faces as a
// uchar count and int32 indices.
std::string WritePly(const Mesh& mesh, const MeshInfo& info);
// Legacy VTK 3.0 ASCII POLYDATA: POINTS (double) and POLYGONS, numbers in their shortest
// round-trip form (the JSON's text).
std::string WriteVtk(const Mesh& mesh, const MeshInfo& info);

}  // namespace pkbarrier::api::exports

#endif  // PKBARRIER_API_SRC_EXPORT_WRITERS_H_
