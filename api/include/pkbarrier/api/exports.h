// Exports of a capture_region result as files that analysis tools open directly (issue 15):
// the level-set value function as NetCDF-4 with CF-1.8 conventions (xarray.open_dataset,
// ncdump, ParaView's NetCDF reader) and the document's zero isosurface as a PLY or legacy
// VTK POLYDATA mesh (ParaView, MeshLab, Blender). The HTTP service serves them at
// GET /v1/results/{hash}/values.nc, /isosurface.ply and /isosurface.vtk; the CLI writes them
// with `pkbarrier analyze --format netcdf|ply|vtk -o FILE`. api/README.md "Exports" describes
// each file's contents.
//
// What each reads:
//   - NetCDF: the value function itself (the intermediate, api/intermediates.h): every node
//     of the grid, all five dimensions for variable velocity (v_p, v_e, x, y, psi), as
//     float32, the same float32 as the document's `values` (output.values base64_float32),
//     bit for bit; the grid's node coordinates in float64; the document's game block, time
//     and canonical request as attributes.
//   - PLY, VTK: the document's `isosurface` (its vertices [p_ft, q_ft, psi_rad] and
//     triangles as the JSON has them; for variable velocity the 3-D slice at the start
//     speeds), so the mesh has the document's vertex and triangle counts.
//
// Sizes: the NetCDF file is 4 bytes per grid node (no compression) plus the coordinates, the
// canonical request and a header of a few kB: at most 16 MB of values for the largest
// admitted grid (4,000,000 nodes, api/README.md), and a request within the body limit
// (1 MiB by default), so under 17.1 MB in all. A PLY mesh is 24 bytes per vertex and 13 per triangle, a VTK one at most
// about the same text as the document's JSON mesh: both within the result budget that
// admitted the document (64 MB by default).
//
// Thread-safety: the functions are reentrant. The netCDF-C library (and the HDF5 library
// under it) is not thread-safe: every netCDF call of this module is made under one
// process-wide mutex, so exports from concurrent threads are serialised while they write
// NetCDF (a 16 MB file takes well under a second).
#ifndef PKBARRIER_API_EXPORTS_H_
#define PKBARRIER_API_EXPORTS_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/expected.h"
#include "pkbarrier/api/intermediates.h"

namespace pkbarrier::api {

enum class ExportFormat { kNetcdf, kPly, kVtk };
const char* ExportFormatToString(ExportFormat format);  // "netcdf", "ply", "vtk"
// False (and *format unchanged) for another name.
bool StringToExportFormat(const std::string& name, ExportFormat* format);
// The file name under /v1/results/{hash}/: "values.nc", "isosurface.ply", "isosurface.vtk".
const char* ExportFileName(ExportFormat format);
// The media type served: "application/x-netcdf" (Unidata's, as THREDDS serves NetCDF),
// "application/octet-stream" (binary PLY: no media type is registered for it) and
// "text/plain; charset=us-ascii" (legacy VTK is ASCII text; none is registered either).
const char* ExportContentType(ExportFormat format);
// Whether the export reads the value function (NetCDF) rather than the document alone.
bool ExportReadsValueFunction(ExportFormat format);

// Why a result has no export in a format.
enum class ExportRefusalReason {
  kNotACaptureRegion,         // another kind: it has no value function or isosurface
  kStatusNotOk,               // the solve did not finish (the document has no isosurface, no values)
  kNoIsosurface,              // PLY/VTK of a result computed with output.isosurface false
  kValueFunctionUnavailable,  // NetCDF: the value function is no longer kept (or was never stored)
};
// "not_a_capture_region", "status_not_ok", "no_isosurface", "value_function_unavailable".
const char* ExportRefusalReasonToString(ExportRefusalReason reason);

struct ExportRefusal {
  ExportRefusalReason reason = ExportRefusalReason::kNotACaptureRegion;
  std::string detail;  // a sentence for the client: what is missing and what to do
};

// The result document `body` (its JSON text) with only the members an export of `format`
// reads: kind, status, message, model, request, game, time, grid, slice_speeds, and for the
// meshes isosurface. The others (the megabytes of `values`, the slices) are skipped while
// parsing, never built. Throws nlohmann::json::parse_error for text that is not JSON.
nlohmann::json ParseForExport(std::string_view body, ExportFormat format);

// The refusal that the document alone decides (its kind, its status, its isosurface), or
// nullopt when it has what `format` needs (NetCDF then still needs its value function).
std::optional<ExportRefusal> CheckExportable(const nlohmann::json& document, ExportFormat format);

// The file of `format` for the result `document` (a result document, analysis.h) whose hash
// is `hash` (written into the file). `value_function` is the result's value function, read
// by the NetCDF export only (empty: refused with kValueFunctionUnavailable). Throws
// InternalError when the value function does not match the document's grid, when the
// document's mesh is malformed, or when the netCDF library fails.
Expected<std::string, ExportRefusal> ExportResult(const nlohmann::json& document, const std::string& hash,
                                                  const ValueFunctionIntermediate& value_function,
                                                  ExportFormat format);

// One place the value function of a result may be kept: a result hash, and the canonical
// request whose result it is (POSTing that request computes it again when it is not cached).
struct ValueFunctionSource {
  std::string hash;
  nlohmann::json request;
};
// Where the value function of the result `document` (hash `hash`) is kept, in the order to
// look: `hash` itself (a capture_region with the default outputs is its value function's own
// request), then the capture_region it depends on (DependenciesOf: other outputs, or variable
// velocity at other start speeds). Empty for a document that CheckExportable refuses. The
// document's canonical request is validated again for this (a stored result keeps no
// resolved request); one this build refuses gives `hash` alone.
std::vector<ValueFunctionSource> ValueFunctionSources(const nlohmann::json& document, const std::string& hash);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_EXPORTS_H_
