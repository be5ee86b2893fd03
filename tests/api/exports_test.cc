// The exports of a capture_region result (api/exports.h): the NetCDF file read back with the
// netCDF C API (and with `ncdump -h`, and from Python when netCDF4 is there) holds the
// document's values and grid with CF units and the game as attributes; the PLY and VTK
// meshes, parsed here, are the document's isosurface; results without a value function or
// mesh are refused with the reason.
#include <cmath>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/exports.h"
#include "pkbarrier/api/version.h"
#include "api_test_util.h"
#include "level_set_requests.h"
#include "support/export_readers.h"
#include "support/temp_dir.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;
using testing::DecodeFloat32Values;
using testing::NetcdfContents;
using testing::ParsedMesh;
using testing::ReadNetcdf;

constexpr double kPi = 3.14159265358979323846;
// The document's grid bounds are rounded to 0.001 ft and 1e-6 rad (api/README.md).
constexpr double kGridRoundingFt = 5e-4;
constexpr double kGridRoundingRad = 5e-7;

// A result: its document, hash and value function (what the route and the CLI hold).
struct Result {
  json document;
  std::string hash;
  AnalysisIntermediates produced;
};

Result Compute(const json& request) {
  const Parsed p = ParseOk(request);
  Result r;
  r.hash = p.resolved->hash();
  r.document = RunAnalysisWith(p, RunContext{}, AnalysisIntermediates{}, &r.produced);
  EXPECT_EQ(r.document["status"], "ok") << r.document["message"];
  return r;
}

// The air3D capture region with its values in the document.
const Result& Air3dResult() {
  static const Result r = [] {
    json d = Air3d("capture_region");
    d["output"] = {{"values", "base64_float32"}};
    return Compute(d);
  }();
  return r;
}

std::string Export(const Result& r, ExportFormat format) {
  auto file = ExportResult(r.document, r.hash, r.produced.value_function, format);
  if (!file) {
    ADD_FAILURE() << file.error().detail;
    return {};
  }
  return file.value();
}

// The coordinate variable `name` has the document's axis: its nodes, first node and spacing.
void ExpectAxis(const NetcdfContents& c, const std::string& name, const json& axis, double rounding) {
  ASSERT_TRUE(c.coordinates.count(name)) << name;
  const std::vector<double>& nodes = c.coordinates.at(name);
  ASSERT_EQ(nodes.size(), axis["nodes"].get<std::size_t>()) << name;
  ASSERT_EQ(c.dimensions.at(name), nodes.size()) << name;
  EXPECT_NEAR(nodes.front(), axis["min"].get<double>(), rounding) << name;
  const double spacing = axis["spacing"].get<double>();
  for (std::size_t i = 1; i < nodes.size(); ++i) EXPECT_NEAR(nodes[i] - nodes[i - 1], spacing, 1e-9 * std::abs(spacing)) << name;
}

TEST(Exports, FormatNamesFilesAndMediaTypes) {
  for (ExportFormat f : {ExportFormat::kNetcdf, ExportFormat::kPly, ExportFormat::kVtk}) {
    ExportFormat read = f == ExportFormat::kNetcdf ? ExportFormat::kVtk : ExportFormat::kNetcdf;
    ASSERT_TRUE(StringToExportFormat(ExportFormatToString(f), &read));
    EXPECT_EQ(read, f);
  }
  ExportFormat unchanged = ExportFormat::kPly;
  EXPECT_FALSE(StringToExportFormat("json", &unchanged));
  EXPECT_EQ(unchanged, ExportFormat::kPly);
  EXPECT_STREQ(ExportFileName(ExportFormat::kNetcdf), "values.nc");
  EXPECT_STREQ(ExportFileName(ExportFormat::kPly), "isosurface.ply");
  EXPECT_STREQ(ExportFileName(ExportFormat::kVtk), "isosurface.vtk");
  EXPECT_STREQ(ExportContentType(ExportFormat::kNetcdf), "application/x-netcdf");
  EXPECT_STREQ(ExportContentType(ExportFormat::kPly), "application/octet-stream");
  EXPECT_STREQ(ExportContentType(ExportFormat::kVtk), "text/plain; charset=us-ascii");
  EXPECT_TRUE(ExportReadsValueFunction(ExportFormat::kNetcdf));
  EXPECT_FALSE(ExportReadsValueFunction(ExportFormat::kPly));
}

// The values read back through the netCDF C API are the document's float32 values, bit for
// bit, on the document's grid, with CF units, long names and the sign convention, and the
// game, time and request as attributes.
TEST(Exports, NetcdfHoldsTheDocumentsValuesGridAndGame) {
  const Result& r = Air3dResult();
  const NetcdfContents c = ReadNetcdf(Export(r, ExportFormat::kNetcdf));
  EXPECT_EQ(c.format, "netCDF-4");
  EXPECT_EQ(c.value_dimensions, (std::vector<std::string>{"x", "y", "psi"}));
  const json& grid = r.document["grid"];
  ExpectAxis(c, "x", grid["x_ft"], kGridRoundingFt);
  ExpectAxis(c, "y", grid["y_ft"], kGridRoundingFt);
  ExpectAxis(c, "psi", grid["psi_rad"], kGridRoundingRad);
  EXPECT_NEAR(c.coordinates.at("psi").front(), -kPi, 1e-12);  // periodic [−π, π): π is not a node
  EXPECT_LT(c.coordinates.at("psi").back(), kPi);
  // The values: exactly the document's (the same float32 of the same doubles).
  const std::vector<float> json_values = DecodeFloat32Values(r.document["values"]);
  ASSERT_EQ(c.values.size(), json_values.size());
  EXPECT_TRUE(c.values == json_values);
  EXPECT_EQ(c.values.size(), 27u * 21u * 24u);
  // Units and names (CF).
  EXPECT_EQ(c.variable_text.at("x").at("units"), "ft");
  EXPECT_EQ(c.variable_text.at("y").at("units"), "ft");
  EXPECT_EQ(c.variable_text.at("psi").at("units"), "rad");
  EXPECT_EQ(c.variable_text.at("value").at("units"), "ft");
  EXPECT_EQ(c.variable_text.at("p").at("units"), "ft");
  for (const char* v : {"x", "y", "psi", "p", "value", "request"}) {
    EXPECT_FALSE(c.variable_text.at(v).at("long_name").empty()) << v;
  }
  EXPECT_NE(c.variable_text.at("value").at("comment").find("V <= 0 inside the capture set"), std::string::npos);
  EXPECT_EQ(c.variable_text.at("value").at("coordinates"), "p");
  EXPECT_NE(c.variable_text.at("psi").at("comment").find("periodic"), std::string::npos);
  // p = x + the target's offset (0 for a circle).
  EXPECT_EQ(c.coordinates.at("p"), c.coordinates.at("x"));
  // Global attributes: CF's, the result's identity, the game and the solve's time.
  EXPECT_EQ(c.global_text.at("Conventions"), "CF-1.8");
  EXPECT_EQ(c.global_text.at("result_hash"), r.hash);
  EXPECT_EQ(c.global_text.at("pkbarrier_version"), kCodeVersion);
  EXPECT_EQ(c.global_text.at("schema_version"), kSchemaVersion);
  EXPECT_EQ(c.global_text.at("kind"), "capture_region");
  EXPECT_EQ(c.global_text.at("model"), "constant_velocity");
  EXPECT_EQ(c.global_text.at("status"), "ok");
  EXPECT_EQ(c.global_text.at("target_type"), "circle");
  const json& game = r.document["game"];
  EXPECT_EQ(c.global_numbers.at("pursuer_speed_ft_s").at(0), game["pursuer"]["speed_ft_s"].get<double>());
  EXPECT_EQ(c.global_numbers.at("evader_speed_ft_s").at(0), game["evader"]["speed_ft_s"].get<double>());
  EXPECT_EQ(c.global_numbers.at("pursuer_turn_rate_max_rad_s").at(0), game["pursuer"]["turn_rate_max_rad_s"].get<double>());
  EXPECT_EQ(c.global_numbers.at("evader_turn_rate_max_rad_s").at(0), game["evader"]["turn_rate_max_rad_s"].get<double>());
  EXPECT_EQ(c.global_numbers.at("target_radius_ft").at(0), 5.0);
  EXPECT_EQ(c.global_numbers.at("horizon_s").at(0), 2.8);
  EXPECT_EQ(c.global_numbers.at("t_reached_s").at(0), r.document["time"]["t_reached_s"].get<double>());
  EXPECT_EQ(c.global_numbers.at("steps").at(0), r.document["time"]["steps"].get<double>());
  EXPECT_EQ(c.global_numbers.at("p_offset_ft").at(0), 0.0);
  EXPECT_EQ(json::parse(c.request), r.document["request"]);
}

// The 5-D value function: every dimension, speeds first as the grid is laid out, with the
// document's values; p = x + the P_K contour's offset.
TEST(Exports, VariableVelocityNetcdfHasAllFiveDimensions) {
  json d = VvLevelSet("capture_region");
  d["output"] = {{"values", "base64_float32"}};
  const Result r = Compute(d);
  const NetcdfContents c = ReadNetcdf(Export(r, ExportFormat::kNetcdf));
  EXPECT_EQ(c.value_dimensions, (std::vector<std::string>{"v_p", "v_e", "x", "y", "psi"}));
  const json& grid = r.document["grid"];
  ExpectAxis(c, "v_p", grid["pursuer_speed_ft_s"], kGridRoundingFt);
  ExpectAxis(c, "v_e", grid["evader_speed_ft_s"], kGridRoundingFt);
  ExpectAxis(c, "x", grid["x_ft"], kGridRoundingFt);
  ExpectAxis(c, "y", grid["y_ft"], kGridRoundingFt);
  ExpectAxis(c, "psi", grid["psi_rad"], kGridRoundingRad);
  EXPECT_EQ(c.variable_text.at("v_p").at("units"), "ft s-1");
  EXPECT_EQ(c.variable_text.at("v_e").at("units"), "ft s-1");
  EXPECT_TRUE(c.values == DecodeFloat32Values(r.document["values"]));
  EXPECT_EQ(c.values.size(), 5u * 5u * 11u * 13u * 19u);
  EXPECT_EQ(c.global_text.at("model"), "variable_velocity");
  EXPECT_EQ(c.global_numbers.at("slice_speed_pursuer_ft_s").at(0), 850.0);
  EXPECT_EQ(c.global_numbers.at("slice_speed_evader_ft_s").at(0), 780.0);
  EXPECT_EQ(c.global_text.at("target_type"), "pk_contour");
  EXPECT_EQ(c.global_numbers.at("target_pk").at(0), r.document["game"]["target"]["pk"].get<double>());
  const double offset = grid["p_offset_ft"].get<double>();
  EXPECT_EQ(offset, 5000.0);
  ASSERT_EQ(c.coordinates.at("p").size(), c.coordinates.at("x").size());
  for (std::size_t i = 0; i < c.coordinates.at("x").size(); ++i) {
    EXPECT_EQ(c.coordinates.at("p")[i], c.coordinates.at("x")[i] + offset);
  }
  // The meshes are the document's: its 3-D slice at the start speeds.
  ASSERT_TRUE(r.document.contains("isosurface"));
  const ParsedMesh ply = testing::ParsePly(Export(r, ExportFormat::kPly));
  EXPECT_EQ(ply.vertices.size(), r.document["isosurface"]["vertices"].size());
  EXPECT_EQ(ply.triangles.size(), r.document["isosurface"]["triangles"].size());
  EXPECT_GT(ply.triangles.size(), 0u);
}

void ExpectDocumentMesh(const ParsedMesh& mesh, const json& isosurface) {
  const json& vertices = isosurface["vertices"];
  const json& triangles = isosurface["triangles"];
  ASSERT_EQ(mesh.vertices.size(), vertices.size());
  ASSERT_EQ(mesh.triangles.size(), triangles.size());
  ASSERT_EQ(mesh.triangles.size(), isosurface["triangle_count"].get<std::size_t>());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) ASSERT_EQ(mesh.vertices[i][k], vertices[i][k].get<double>()) << i;
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) ASSERT_EQ(mesh.triangles[i][k], triangles[i][k].get<long>()) << i;
  }
}

// The PLY and VTK meshes, parsed back, are the document's isosurface: its vertex and
// triangle counts, vertices and triangles.
TEST(Exports, MeshesAreTheDocumentsIsosurface) {
  const Result& r = Air3dResult();
  ASSERT_GT(r.document["isosurface"]["triangle_count"].get<int>(), 100);
  const ParsedMesh ply = testing::ParsePly(Export(r, ExportFormat::kPly));
  ExpectDocumentMesh(ply, r.document["isosurface"]);
  EXPECT_EQ(ply.header.at(0), "ply");
  EXPECT_EQ(ply.header.at(1), "format binary_little_endian 1.0");
  const std::string header = [&] {
    std::string all;
    for (const std::string& line : ply.header) all += line + "\n";
    return all;
  }();
  EXPECT_NE(header.find("comment result " + r.hash), std::string::npos);
  EXPECT_NE(header.find("property list uchar int vertex_indices"), std::string::npos);
  const ParsedMesh vtk = testing::ParseVtk(Export(r, ExportFormat::kVtk));
  ExpectDocumentMesh(vtk, r.document["isosurface"]);
  EXPECT_EQ(vtk.header.at(0), "# vtk DataFile Version 3.0");
  EXPECT_LE(vtk.header.at(1).size(), 256u);
  EXPECT_NE(vtk.header.at(1).find(r.hash), std::string::npos);
  EXPECT_EQ(vtk.header.at(2), "ASCII");
  EXPECT_EQ(vtk.header.at(3), "DATASET POLYDATA");
}

// `ncdump -h` (Debian netcdf-bin, in tools/install_deps.sh) reads the file and shows the
// declared dimensions, units and attributes.
TEST(Exports, NcdumpShowsTheDimensionsUnitsAndAttributes) {
  if (!testing::OnPath("ncdump")) {
    GTEST_SKIP() << "ncdump is not installed (Debian netcdf-bin; tools/install_deps.sh installs it)";
  }
  const Result& r = Air3dResult();
  testing::TempDir dir;
  const std::string path = dir.File("values.nc");
  {
    std::ofstream file(path, std::ios::binary);
    file << Export(r, ExportFormat::kNetcdf);
  }
  int status = 0;
  const std::string header = testing::RunCommand("ncdump -h '" + path + "'", &status);
  ASSERT_EQ(status, 0) << header;
  for (const std::string& line :
       {std::string("x = 27 ;"), std::string("y = 21 ;"), std::string("psi = 24 ;"), std::string("double x(x) ;"),
        std::string("double psi(psi) ;"), std::string("double p(x) ;"), std::string("float value(x, y, psi) ;"),
        std::string("string request ;"), std::string("x:units = \"ft\" ;"), std::string("y:units = \"ft\" ;"),
        std::string("psi:units = \"rad\" ;"), std::string("value:units = \"ft\" ;"),
        std::string("value:coordinates = \"p\" ;"), std::string("value:long_name = "), std::string("value:comment = "),
        std::string(":Conventions = \"CF-1.8\" ;"), std::string(":result_hash = \"" + r.hash + "\" ;"),
        std::string(":pkbarrier_version = \"") + kCodeVersion + "\" ;", std::string(":pursuer_speed_ft_s = 5. ;"),
        std::string(":pursuer_turn_rate_max_rad_s = 1. ;"), std::string(":target_type = \"circle\" ;"),
        std::string(":horizon_s = 2.8 ;"), std::string(":converged = ")}) {
    EXPECT_NE(header.find(line), std::string::npos) << "missing: " << line << "\n" << header;
  }
}

// xarray.open_dataset reads the file through netCDF4-python: open it there when a python3
// with netCDF4 (Debian python3-netcdf4) is available.
TEST(Exports, OpensInPythonNetcdf4) {
  std::string python;
  for (const char* candidate : {"python3", "/usr/bin/python3"}) {
    int status = 0;
    testing::RunCommand(std::string(candidate) + " -c 'import netCDF4'", &status);
    if (status == 0) {
      python = candidate;
      break;
    }
  }
  if (python.empty()) GTEST_SKIP() << "no python3 with netCDF4 (Debian python3-netcdf4): not checked from Python";
  const Result& r = Air3dResult();
  testing::TempDir dir;
  const std::string path = dir.File("values.nc");
  {
    std::ofstream file(path, std::ios::binary);
    file << Export(r, ExportFormat::kNetcdf);
  }
  const std::string script =
      "import json, netCDF4\n"
      "d = netCDF4.Dataset('" + path + "')\n"
      "v = d.variables['value']\n"
      "print(json.dumps({'shape': list(v.shape), 'dims': list(v.dimensions), 'units': v.units,\n"
      "                  'conventions': d.Conventions, 'hash': d.result_hash, 'x0': float(d.variables['x'][0]),\n"
      "                  'v0': float(v[0, 0, 0])}))\n";
  std::ofstream(dir.File("read.py")) << script;
  int status = 0;
  const std::string out = testing::RunCommand(python + " '" + dir.File("read.py") + "'", &status);
  ASSERT_EQ(status, 0) << out;
  const json read = json::parse(out);
  EXPECT_EQ(read["shape"], json::array({27, 21, 24}));
  EXPECT_EQ(read["dims"], json::array({"x", "y", "psi"}));
  EXPECT_EQ(read["units"], "ft");
  EXPECT_EQ(read["conventions"], "CF-1.8");
  EXPECT_EQ(read["hash"], r.hash);
  EXPECT_EQ(read["x0"], -6.0);
  EXPECT_EQ(read["v0"].get<double>(), static_cast<double>(DecodeFloat32Values(r.document["values"]).at(0)));
}

// Each result that has nothing to export in a format says why.
TEST(Exports, ResultsWithoutValuesOrMeshAreRefusedWithTheReason) {
  const Result& r = Air3dResult();
  auto refusal = [&](const json& document, const ValueFunctionIntermediate& vf, ExportFormat format) {
    auto file = ExportResult(document, r.hash, vf, format);
    EXPECT_FALSE(file.has_value());
    return file.has_value() ? ExportRefusal{} : file.error();
  };
  const json dispersal = Compute(json{{"kind", "dispersal"},
                                  {"game",
                                   {{"pursuer", {{"speed_ft_s", 850}}},
                                    {"evader", {{"speed_ft_s", 780}}},
                                    {"target", {{"pk", 0.5555555555555556}}}}}})
                             .document;
  for (ExportFormat f : {ExportFormat::kNetcdf, ExportFormat::kPly, ExportFormat::kVtk}) {
    const ExportRefusal e = refusal(dispersal, r.produced.value_function, f);
    EXPECT_EQ(e.reason, ExportRefusalReason::kNotACaptureRegion);
    EXPECT_NE(e.detail.find("kind dispersal"), std::string::npos) << e.detail;
    EXPECT_TRUE(ValueFunctionSources(dispersal, r.hash).empty());
  }
  json simulate = {{"kind", "simulate"}, {"status", "ok"}};
  EXPECT_NE(refusal(simulate, {}, ExportFormat::kNetcdf).detail.find("submit that request"), std::string::npos);
  json failed = r.document;
  failed["status"] = "solver_failure";
  failed["message"] = "cfl failure";
  const ExportRefusal not_ok = refusal(failed, r.produced.value_function, ExportFormat::kNetcdf);
  EXPECT_EQ(not_ok.reason, ExportRefusalReason::kStatusNotOk);
  EXPECT_NE(not_ok.detail.find("solver_failure (cfl failure)"), std::string::npos) << not_ok.detail;
  json no_mesh = r.document;
  no_mesh.erase("isosurface");
  EXPECT_EQ(refusal(no_mesh, {}, ExportFormat::kPly).reason, ExportRefusalReason::kNoIsosurface);
  EXPECT_EQ(refusal(no_mesh, {}, ExportFormat::kVtk).reason, ExportRefusalReason::kNoIsosurface);
  EXPECT_TRUE(ExportResult(no_mesh, r.hash, r.produced.value_function, ExportFormat::kNetcdf).has_value());
  const ExportRefusal gone = refusal(r.document, {}, ExportFormat::kNetcdf);
  EXPECT_EQ(gone.reason, ExportRefusalReason::kValueFunctionUnavailable);
  EXPECT_STREQ(ExportRefusalReasonToString(gone.reason), "value_function_unavailable");
  // The meshes read the document only.
  EXPECT_TRUE(ExportResult(r.document, r.hash, {}, ExportFormat::kPly).has_value());
  // A value function of another grid is a bug, not a refusal.
  const Result other = Compute(Air3d("capture_region"));
  json wrong_grid = r.document;
  wrong_grid["grid"]["x_ft"]["nodes"] = 28;
  EXPECT_THROW(ExportResult(wrong_grid, r.hash, other.produced.value_function, ExportFormat::kNetcdf), InternalError);
}

// The route parses only what an export reads (not the megabytes of values), and makes the
// same files from that as from the whole document.
TEST(Exports, ParseForExportKeepsWhatTheExportsRead) {
  const Result& r = Air3dResult();
  const std::string body = r.document.dump();
  const json for_netcdf = ParseForExport(body, ExportFormat::kNetcdf);
  EXPECT_FALSE(for_netcdf.contains("values"));
  EXPECT_FALSE(for_netcdf.contains("isosurface"));
  EXPECT_FALSE(for_netcdf.contains("slices"));
  for (const char* key : {"kind", "status", "message", "request", "game", "time", "grid"}) {
    EXPECT_EQ(for_netcdf.at(key), r.document.at(key)) << key;
  }
  EXPECT_TRUE(ExportResult(for_netcdf, r.hash, r.produced.value_function, ExportFormat::kNetcdf).value() ==
              Export(r, ExportFormat::kNetcdf));
  const json for_mesh = ParseForExport(body, ExportFormat::kPly);
  EXPECT_EQ(for_mesh.at("isosurface"), r.document.at("isosurface"));
  EXPECT_FALSE(for_mesh.contains("values"));
  EXPECT_EQ(ExportResult(for_mesh, r.hash, {}, ExportFormat::kVtk).value(), Export(r, ExportFormat::kVtk));
  EXPECT_THROW(ParseForExport("{", ExportFormat::kPly), json::parse_error);
}

// The value function of a capture_region with other outputs is its dependency's (the same
// computation with the default outputs); with variable velocity that at the middle speeds.
TEST(Exports, ValueFunctionSourcesFollowTheDependency) {
  const Result own = Compute(Air3d("capture_region"));
  const std::vector<ValueFunctionSource> own_sources = ValueFunctionSources(own.document, own.hash);
  ASSERT_EQ(own_sources.size(), 1u);
  EXPECT_EQ(own_sources[0].hash, own.hash);
  const Result& with_values = Air3dResult();
  const std::vector<ValueFunctionSource> sources = ValueFunctionSources(with_values.document, with_values.hash);
  ASSERT_EQ(sources.size(), 2u);
  EXPECT_EQ(sources[0].hash, with_values.hash);
  EXPECT_EQ(sources[1].hash, own.hash);
  EXPECT_EQ(sources[1].request, own.document["request"]);
  // Its value function is the one of the default outputs: the same file but for the hash.
  const NetcdfContents a = ReadNetcdf(Export(own, ExportFormat::kNetcdf));
  const NetcdfContents b = ReadNetcdf(Export(with_values, ExportFormat::kNetcdf));
  EXPECT_TRUE(a.values == b.values);
  const Result vv = Compute(VvLevelSet("capture_region"));
  const std::vector<ValueFunctionSource> vv_sources = ValueFunctionSources(vv.document, vv.hash);
  ASSERT_EQ(vv_sources.size(), 2u);
  EXPECT_EQ(vv_sources[1].request["game"]["pursuer"]["speed_ft_s"], 0.5 * (700.0 + 930.0));
}

// The netCDF library is not thread-safe: exports from several threads at once are
// serialised and each gets the same bytes as a lone export.
TEST(Exports, ConcurrentNetcdfExportsGiveTheSameBytes) {
  const Result& r = Air3dResult();
  const std::string expected = Export(r, ExportFormat::kNetcdf);
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(Export(r, ExportFormat::kNetcdf), expected);  // deterministic
  constexpr int kThreads = 4, kEach = 5;
  std::vector<std::string> got(kThreads * kEach);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kEach; ++i) {
        auto file = ExportResult(r.document, r.hash, r.produced.value_function, ExportFormat::kNetcdf);
        if (file) got[static_cast<std::size_t>(t * kEach + i)] = file.value();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::string& bytes : got) EXPECT_TRUE(bytes == expected);
}

}  // namespace
}  // namespace pkbarrier::api
