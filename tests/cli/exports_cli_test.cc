// `pkbarrier analyze --format netcdf|ply|vtk -o FILE`: the exports of a capture_region
// result written by the CLI (api/exports.h), and its refusals (no -o, another kind, no
// isosurface) as bad usage or bad input before anything runs.
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "support/export_readers.h"

namespace pkbarrier::testing {
namespace {

using nlohmann::json;

// The air3D capture region on a coarse grid (about 0.1 s), its values in the document.
const char kRequest[] =
    R"({"kind":"capture_region","game":{"pursuer":{"speed_ft_s":5,"turn_rate_rad_s":1},)"
    R"("evader":{"speed_ft_s":5,"turn_rate_rad_s":1},"target":{"type":"circle","radius_ft":5}},)"
    R"("grid":{"x_ft":{"min":-6,"max":20,"nodes":27},"y_ft":{"min":-10,"max":10,"nodes":21},"psi_nodes":24},)"
    R"("horizon_s":2.8,"output":{"values":"base64_float32"}})";

TEST(CliExports, WritesTheNetcdfPlyAndVtkFilesOfACaptureRegion) {
  const std::string request = Quote(WriteTempFile(kRequest));
  const std::string json_path = WriteTempFile("") + ".json";
  const CliRun as_json = RunCli("analyze -q --compact -o " + Quote(json_path) + " " + request);
  ASSERT_EQ(as_json.exit_code, 0) << as_json.err;
  const json document = json::parse(ReadFile(json_path));

  const std::string nc_path = WriteTempFile("") + ".nc";
  const CliRun nc = RunCli("analyze -q --format netcdf -o " + Quote(nc_path) + " " + request);
  ASSERT_EQ(nc.exit_code, 0) << nc.err;
  EXPECT_TRUE(nc.out.empty());
  const NetcdfContents contents = ReadNetcdf(ReadFile(nc_path));
  EXPECT_EQ(contents.value_dimensions, (std::vector<std::string>{"x", "y", "psi"}));
  EXPECT_TRUE(contents.values == DecodeFloat32Values(document["values"]));
  EXPECT_EQ(json::parse(contents.request), document["request"]);
  EXPECT_EQ(contents.global_text.at("result_hash").size(), 64u);
  if (OnPath("ncdump")) {
    int status = 0;
    const std::string header = RunCommand("ncdump -h " + Quote(nc_path), &status);
    EXPECT_EQ(status, 0) << header;
    EXPECT_NE(header.find("float value(x, y, psi) ;"), std::string::npos) << header;
  }

  // The meshes: the document's isosurface, parsed back.
  for (const char* format : {"ply", "vtk"}) {
    const std::string mesh_path = WriteTempFile("") + "." + format;
    const CliRun mesh_run = RunCli(std::string("analyze -q --format ") + format + " -o " + Quote(mesh_path) + " " + request);
    ASSERT_EQ(mesh_run.exit_code, 0) << format << ": " << mesh_run.err;
    const std::string bytes = ReadFile(mesh_path);
    const ParsedMesh mesh = std::string(format) == "ply" ? ParsePly(bytes) : ParseVtk(bytes);
    EXPECT_EQ(mesh.vertices.size(), document["isosurface"]["vertices"].size()) << format;
    EXPECT_EQ(mesh.triangles.size(), document["isosurface"]["triangle_count"].get<std::size_t>()) << format;
  }
}

TEST(CliExports, RefusesWhatHasNoSuchFileBeforeRunning) {
  const std::string request = Quote(WriteTempFile(kRequest));
  // A file format needs a file.
  const CliRun no_file = RunCli("analyze --format netcdf " + request);
  EXPECT_EQ(no_file.exit_code, 2);
  EXPECT_NE(no_file.err.find("--format netcdf writes a file: give -o FILE"), std::string::npos) << no_file.err;
  const CliRun unknown = RunCli("analyze --format hdf5 -o x.h5 " + request);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--format"), std::string::npos) << unknown.err;
  // Another kind: a validation problem naming /kind, and no file.
  const std::string out = WriteTempFile("") + ".nc";
  const CliRun dispersal = RunCli("analyze --format netcdf -o " + Quote(out) + " " +
                                  Quote(DataFile("chapter5_dispersal.request.json")));
  EXPECT_EQ(dispersal.exit_code, 2);
  EXPECT_NE(dispersal.err.find("/kind"), std::string::npos) << dispersal.err;
  EXPECT_NE(dispersal.err.find("exports a capture_region result"), std::string::npos) << dispersal.err;
  EXPECT_EQ(dispersal.Json()["type"], "https://pkbarrier.dev/problems/validation");
  EXPECT_TRUE(ReadFile(out).empty());
  // A mesh of a request without its isosurface.
  json no_mesh = json::parse(kRequest);
  no_mesh["output"]["isosurface"] = false;
  const CliRun ply = RunCli("analyze --format ply -o " + Quote(out) + " " + Quote(WriteTempFile(no_mesh.dump())));
  EXPECT_EQ(ply.exit_code, 2);
  EXPECT_NE(ply.err.find("/output/isosurface"), std::string::npos) << ply.err;
}

}  // namespace
}  // namespace pkbarrier::testing
