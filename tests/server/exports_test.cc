// GET /v1/results/{hash}/values.nc, /isosurface.ply, /isosurface.vtk: the files of a cached
// capture_region result (api/exports.h), their media types and ETags; 404 for an unknown
// hash, 409 with the reason for a result that has no such file.
#include "support/export_readers.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

using testing::DecodeFloat32Values;
using testing::NetcdfContents;
using testing::ParsedMesh;

// The result path (/v1/results/{hash}) of `body`, computed on `c`.
std::string ResultPath(httplib::Client& c, const std::string& body) {
  auto r = PostJson(c, "/v1/analyses", body, {{"Prefer", "wait=60"}});
  EXPECT_TRUE(r);
  if (!r) return {};
  EXPECT_TRUE(r->status == 200 || r->status == 422) << r->body.substr(0, 300);
  return r->get_header_value("Content-Location");
}

std::string HashOf(const std::string& result_path) { return result_path.substr(result_path.rfind('/') + 1); }

const char* const kFiles[] = {"values.nc", "isosurface.ply", "isosurface.vtk"};

// Each file of the result at `path` is refused: 409 export-unavailable with `reason`, its
// detail naming `detail_has`.
void ExpectEveryFileRefused(httplib::Client& c, const std::string& path, const std::string& reason,
                            const std::string& detail_has) {
  for (const char* file : kFiles) {
    auto r = c.Get((path + "/" + file).c_str());
    ExpectProblem(r, 409);
    const json p = json::parse(r->body);
    EXPECT_EQ(p["type"], "https://pkbarrier.dev/problems/export-unavailable") << file;
    EXPECT_EQ(p["reason"], reason) << file;
    EXPECT_EQ(p["result_hash"], HashOf(path)) << file;
    EXPECT_NE(p["detail"].get<std::string>().find(detail_has), std::string::npos) << p["detail"];
  }
}

// A capture_region with its values in the document (so they can be compared) and a slice.
std::string WithValues(const char* request) {
  json j = json::parse(request);
  j["output"] = {{"values", "base64_float32"}};
  return j.dump();
}

TEST(Exports, ServesTheValueFunctionAndTheIsosurfaceOfACaptureRegion) {
  TestServer s;
  auto c = s.Client();
  const std::string path = ResultPath(c, kCaptureRegion);
  ASSERT_FALSE(path.empty());
  const json document = json::parse(c.Get(path.c_str())->body);
  const double hits = static_cast<double>(s.service().cache().Hits());
  const double misses = static_cast<double>(s.service().cache().Misses());

  auto nc = c.Get((path + "/values.nc").c_str());
  ASSERT_TRUE(nc);
  ASSERT_EQ(nc->status, 200) << nc->body.substr(0, 300);
  EXPECT_EQ(nc->get_header_value("Content-Type"), "application/x-netcdf");
  EXPECT_EQ(nc->get_header_value("Content-Disposition"),
            "attachment; filename=\"" + HashOf(path).substr(0, 16) + "-values.nc\"");
  EXPECT_EQ(nc->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
  const std::string etag = nc->get_header_value("ETag");
  EXPECT_EQ(etag, "W/\"" + HashOf(path) + "/values.nc\"");
  const NetcdfContents contents = testing::ReadNetcdf(nc->body);
  EXPECT_EQ(contents.value_dimensions, (std::vector<std::string>{"x", "y", "psi"}));
  EXPECT_EQ(contents.dimensions.at("x"), document["grid"]["x_ft"]["nodes"].get<std::size_t>());
  EXPECT_EQ(contents.global_text.at("result_hash"), HashOf(path));
  EXPECT_EQ(contents.variable_text.at("value").at("units"), "ft");
  // A reader's look-up: no cache hit or miss (those count the analyses' dependencies).
  EXPECT_EQ(static_cast<double>(s.service().cache().Hits()), hits);
  EXPECT_EQ(static_cast<double>(s.service().cache().Misses()), misses);
  auto again = c.Get((path + "/values.nc").c_str(), {{"If-None-Match", etag}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_TRUE(again->body.empty());
  auto head = c.Head((path + "/values.nc").c_str());
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);

  const json& isosurface = document["isosurface"];
  auto ply = c.Get((path + "/isosurface.ply").c_str());
  ASSERT_TRUE(ply);
  ASSERT_EQ(ply->status, 200);
  EXPECT_EQ(ply->get_header_value("Content-Type"), "application/octet-stream");
  EXPECT_EQ(ply->get_header_value("ETag"), "W/\"" + HashOf(path) + "/isosurface.ply\"");
  const ParsedMesh ply_mesh = testing::ParsePly(ply->body);
  EXPECT_EQ(ply_mesh.vertices.size(), isosurface["vertices"].size());
  EXPECT_EQ(ply_mesh.triangles.size(), isosurface["triangle_count"].get<std::size_t>());
  auto vtk = c.Get((path + "/isosurface.vtk").c_str());
  ASSERT_TRUE(vtk);
  ASSERT_EQ(vtk->status, 200);
  EXPECT_EQ(vtk->get_header_value("Content-Type"), "text/plain; charset=us-ascii");
  const ParsedMesh vtk_mesh = testing::ParseVtk(vtk->body);
  EXPECT_EQ(vtk_mesh.vertices.size(), isosurface["vertices"].size());
  EXPECT_EQ(vtk_mesh.triangles.size(), isosurface["triangle_count"].get<std::size_t>());
}

// A capture_region with other outputs keeps no value function of its own: the export reads
// the one cached under the computation's default-output request, and its values are the
// document's, bit for bit.
TEST(Exports, ValuesOfACaptureRegionWithOtherOutputsComeFromItsDependency) {
  TestServer s;
  auto c = s.Client();
  const std::string path = ResultPath(c, WithValues(kCaptureRegion));
  const json document = json::parse(c.Get(path.c_str())->body);
  auto nc = c.Get((path + "/values.nc").c_str());
  ASSERT_TRUE(nc);
  ASSERT_EQ(nc->status, 200) << nc->body.substr(0, 500);
  const NetcdfContents contents = testing::ReadNetcdf(nc->body);
  EXPECT_TRUE(contents.values == DecodeFloat32Values(document["values"]));
  EXPECT_EQ(json::parse(contents.request), document["request"]);
}

// Unknown hashes are 404; results of other kinds, of a failed solve or without an
// isosurface are 409 with the reason.
TEST(Exports, ResultsWithoutSuchAFileAnswerTheReason) {
  TestServer s;
  auto c = s.Client();
  for (const char* file : kFiles) {
    const std::string unknown = "/v1/results/" + std::string(64, 'a') + "/" + file;
    ExpectProblem(c.Get(unknown.c_str()), 404);
    EXPECT_EQ(json::parse(c.Get(unknown.c_str())->body)["type"], "https://pkbarrier.dev/problems/not-found");
    ExpectProblem(c.Get((std::string("/v1/results/not-a-hash/") + file).c_str()), 404);
  }
  const std::string dispersal = ResultPath(c, kDispersal);
  ExpectEveryFileRefused(c, dispersal, "not_a_capture_region", "kind dispersal");
  ExpectProblem(c.Get((dispersal + "/values.nc").c_str(), {{"If-None-Match", "*"}}), 409);  // no file to match
  json no_mesh = json::parse(kCaptureRegion);
  no_mesh["output"] = {{"isosurface", false}};
  const std::string path = ResultPath(c, no_mesh.dump());
  auto ply = c.Get((path + "/isosurface.ply").c_str());
  ExpectProblem(ply, 409);
  EXPECT_EQ(json::parse(ply->body)["reason"], "no_isosurface");
  EXPECT_EQ(json::parse(ply->body)["format"], "ply");
  EXPECT_EQ(c.Get((path + "/values.nc").c_str())->status, 200);
}

// A capture_region whose solve failed (here: a test analysis that reports the solver's
// failure) has no value function or mesh to export.
TEST(Exports, AFailedSolveHasNothingToExport) {
  TestServer s({}, [](const api::ResolvedAnalysis& r, const RunContext& run) {
    api::AnalysisResult result = api::RunAnalysis(r, run);
    result.status = Status::kSolverFailure;
    result.message = "max_steps = 5 reached at tau = 0.1 (the time step collapsed)";
    result.document["status"] = "solver_failure";
    result.document["message"] = result.message;
    result.document.erase("isosurface");
    return result;
  });
  auto c = s.Client();
  ExpectEveryFileRefused(c, ResultPath(c, kCaptureRegion), "status_not_ok", "solver_failure");
}

// The value function of a result can be gone while its document is still cached (here: the
// cache has no room for it beside the held result): 409 with the reason, and the request
// whose result holds it, to POST again.
TEST(Exports, AValueFunctionNoLongerKeptIs409WithTheRequestThatComputesIt) {
  const std::string request = WithValues(kCaptureRegion);
  std::size_t result_bytes = 0, all_bytes = 0;
  json dependency_request;
  {
    TestServer measure;
    auto c = measure.Client();
    const std::string path = ResultPath(c, request);
    result_bytes = measure.service().cache().Peek(HashOf(path))->Bytes();
    all_bytes = measure.service().cache().Bytes();
    ASSERT_GT(all_bytes, result_bytes) << "the dependency was not cached";
    const auto parsed = api::ParseAnalysisRequest(request, api::Limits{});
    ASSERT_TRUE(parsed.has_value());
    dependency_request = api::DependenciesOf(*parsed.value()).at(0).analysis->canonical();
  }
  ServerConfig config;
  config.cache_bytes = all_bytes - 1;  // the held result, not its dependency beside it
  TestServer s(config);
  auto c = s.Client();
  const std::string path = ResultPath(c, request);
  ASSERT_TRUE(s.service().cache().Peek(HashOf(path)));
  auto r = c.Get((path + "/values.nc").c_str());
  ExpectProblem(r, 409);
  const json p = json::parse(r->body);
  EXPECT_EQ(p["reason"], "value_function_unavailable");
  EXPECT_EQ(p["value_function_request"], dependency_request);
  // The meshes need only the document.
  EXPECT_EQ(c.Get((path + "/isosurface.vtk").c_str())->status, 200);
}

}  // namespace
}  // namespace pkbarrier::server
