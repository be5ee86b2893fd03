// The isosurface of a capture_region document as a PLY or legacy VTK mesh (export_writers.h).
#include <charconv>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>

#include "export_writers.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/version.h"

namespace pkbarrier::api::exports {
namespace {

using nlohmann::json;

// What every mesh file says about its axes.
constexpr char kAxes[] = "x = p_ft, y = q_ft, z = psi_rad";

void AppendDouble(std::string* out, double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  for (int b = 0; b < 8; ++b) out->push_back(static_cast<char>((u >> (8 * b)) & 0xff));
}

void AppendInt32(std::string* out, std::int32_t v) {
  const std::uint32_t u = static_cast<std::uint32_t>(v);
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((u >> (8 * b)) & 0xff));
}

// The shortest text that reads back as `v` (as the JSON document writes it).
void AppendNumber(std::string* out, double v) {
  char buffer[32];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof buffer, v);
  if (r.ec != std::errc()) throw InternalError("cannot format a mesh coordinate");
  out->append(buffer, r.ptr);
}

}  // namespace

Mesh MeshOf(const json& isosurface) {
  const json* vertices = isosurface.is_object() && isosurface.contains("vertices") ? &isosurface.at("vertices") : nullptr;
  const json* triangles = isosurface.is_object() && isosurface.contains("triangles") ? &isosurface.at("triangles") : nullptr;
  if (!vertices || !triangles || !vertices->is_array() || !triangles->is_array()) {
    throw InternalError("the document's isosurface has no vertices and triangles arrays");
  }
  if (vertices->size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw InternalError("the document's isosurface has more vertices than an int32 index reaches");
  }
  Mesh mesh;
  mesh.vertices.reserve(vertices->size());
  for (const json& v : *vertices) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
      throw InternalError("an isosurface vertex is not [p_ft, q_ft, psi_rad]");
    }
    mesh.vertices.push_back({v[0].get<double>(), v[1].get<double>(), v[2].get<double>()});
  }
  const auto count = static_cast<std::int64_t>(mesh.vertices.size());
  mesh.triangles.reserve(triangles->size());
  for (const json& t : *triangles) {
    if (!t.is_array() || t.size() != 3) throw InternalError("an isosurface triangle is not [i, j, k]");
    std::array<std::int32_t, 3> indices{};
    for (std::size_t k = 0; k < 3; ++k) {
      if (!t[k].is_number_integer() || t[k].get<std::int64_t>() < 0 || t[k].get<std::int64_t>() >= count) {
        throw InternalError("an isosurface triangle's index is not a vertex");
      }
      indices[k] = static_cast<std::int32_t>(t[k].get<std::int64_t>());
    }
    mesh.triangles.push_back(indices);
  }
  return mesh;
}

std::string WritePly(const Mesh& mesh, const MeshInfo& info) {
  std::string out =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment pkbarrier " + std::string(kCodeVersion) + " capture_region zero isosurface (V = 0), " + info.model + "\n"
      "comment result " + info.hash + "\n"
      "comment " + kAxes + " (E-body; triangles oriented out of the capture set)\n" +
      (info.model == "variable_velocity"
           ? "comment the 3-D slice of the 5-D value function at the start speeds (the document's slice_speeds)\n"
           : "") +
      "element vertex " + std::to_string(mesh.vertices.size()) + "\n"
      "property double x\n"
      "property double y\n"
      "property double z\n"
      "element face " + std::to_string(mesh.triangles.size()) + "\n"
      "property list uchar int vertex_indices\n"
      "end_header\n";
  out.reserve(out.size() + mesh.vertices.size() * 24 + mesh.triangles.size() * 13);
  for (const auto& v : mesh.vertices) {
    for (double c : v) AppendDouble(&out, c);
  }
  for (const auto& t : mesh.triangles) {
    out.push_back(static_cast<char>(3));
    for (std::int32_t i : t) AppendInt32(&out, i);
  }
  return out;
}

std::string WriteVtk(const Mesh& mesh, const MeshInfo& info) {
  // The title line (at most 256 characters): what the mesh is and its axes.
  std::string out = "# vtk DataFile Version 3.0\n"
                    "pkbarrier " + std::string(kCodeVersion) + " capture_region isosurface V = 0, result " + info.hash +
                    ", " + kAxes + "\n"
                    "ASCII\n"
                    "DATASET POLYDATA\n"
                    "POINTS " + std::to_string(mesh.vertices.size()) + " double\n";
  for (const auto& v : mesh.vertices) {
    AppendNumber(&out, v[0]);
    out.push_back(' ');
    AppendNumber(&out, v[1]);
    out.push_back(' ');
    AppendNumber(&out, v[2]);
    out.push_back('\n');
  }
  out += "POLYGONS " + std::to_string(mesh.triangles.size()) + " " + std::to_string(4 * mesh.triangles.size()) + "\n";
  for (const auto& t : mesh.triangles) {
    out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  }
  return out;
}

}  // namespace pkbarrier::api::exports
