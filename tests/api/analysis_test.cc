// RunAnalysis on small in-process requests: result shape, statuses, cancellation.
#include "pkbarrier/api/analysis.h"

#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/api/version.h"
#include "api_test_util.h"
#include "test_util.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json Minimal(const std::string& kind) { return MinimalRequest(kind); }

std::shared_ptr<const ResolvedAnalysis> Request(const json& doc) {
  auto r = ValidateAnalysisRequest(doc);
  if (!r.has_value()) {
    for (const Violation& v : r.error()) ADD_FAILURE() << FormatViolation(v);
    throw std::runtime_error("invalid test request");
  }
  return r.value();
}

json Document(const std::shared_ptr<const ResolvedAnalysis>& analysis, const RunContext& run) {
  return RunAnalysis(*analysis, run).document;
}

TEST(RunAnalysis, EndpointsResultHasTheContractShape) {
  json doc = Minimal("endpoints");
  doc["nu"] = {-0.05, -10.0};
  const auto request = Request(doc);
  const json result = Document(request, {});
  EXPECT_EQ(result["schema_version"], kSchemaVersion);
  EXPECT_EQ(result["code_version"], kCodeVersion);
  EXPECT_EQ(result["kind"], "endpoints");
  EXPECT_EQ(result["status"], "ok");
  EXPECT_EQ(result["request"], request->canonical());
  EXPECT_CLOSE(result["game"]["target"]["contour_semi_minor_ft"].get<double>(), 2000.0, 1e-9);
  EXPECT_EQ(result["game"]["pursuer"]["load_factor_max"], 5.0);  // pilot limit at 850 ft/s
  ASSERT_FALSE(result["end_points"].empty());
  for (const json& ep : result["end_points"]) {
    for (const char* key : {"nu", "half_plane", "branch", "theta_rad", "x1_ft", "x2_ft", "x3_rad", "x4_rad", "p_ft",
                            "q_ft", "lambda", "controls", "hamiltonian_residual", "inside_envelope", "spurious",
                            "forward_check"}) {
      EXPECT_TRUE(ep.contains(key)) << key;
    }
    EXPECT_EQ(ep["lambda"].size(), 4u);
    EXPECT_LT(ep["hamiltonian_residual"].get<double>(), 1e-9);
    // p = x1 + offset on the contour at x4 = 0.
    EXPECT_CLOSE(ep["p_ft"].get<double>(), ep["x1_ft"].get<double>() + 5000.0, 1e-9);
  }
  // ν = −10 has no root on this contour (core reports it).
  EXPECT_EQ(result["nus_without_root"], json({-10.0}));
  EXPECT_FALSE(result["message"].get<std::string>().empty());
  EXPECT_TRUE(result["envelope"]["upper"]["defined"].get<bool>());
  EXPECT_NO_THROW(RequireFinite(result));
}

TEST(RunAnalysis, EndpointsWithLoci) {
  json doc = Minimal("endpoints");
  doc["nu"] = {-0.05};
  doc["loci"] = {{"contour_semi_minor_ft", {{"min", 1000}, {"max", 2500}, {"count", 4}}}};
  const json result = Document(Request(doc), {});
  ASSERT_EQ(result["loci"].size(), 2u);  // one ν × two half planes
  EXPECT_EQ(result["loci"][0]["half_plane"], "upper");
  ASSERT_FALSE(result["loci"][0]["points"].empty());
  EXPECT_EQ(result["loci"][0]["points"][0]["contour_semi_minor_ft"], 1000.0);
  EXPECT_CLOSE(result["loci"][0]["points"][0]["pk"].get<double>(), 1.0 - 1.0 / 9.0, 1e-12);
}

TEST(RunAnalysis, MissingBranchIsANoSolutionItemNotACrash) {
  json doc = Minimal("trajectories");
  doc["end_points"] = {{{"nu", -0.05}, {"half_plane", "upper"}, {"branch", 0}},
                       {{"nu", -0.05}, {"half_plane", "upper"}, {"branch", 99}}};
  doc["integration"] = {{"horizon_s", 5}, {"sample_spacing_s", 1}};
  const json result = Document(Request(doc), {});
  ASSERT_EQ(result["trajectories"].size(), 2u);
  const json& good = result["trajectories"][0];
  EXPECT_EQ(good["status"], "ok");
  EXPECT_EQ(good["termination"], "horizon");
  EXPECT_EQ(good["samples"].size(), 6u);  // t = 0, −1, …, −5
  EXPECT_EQ(good["end_point"]["branch"], 0);
  const json& missing = result["trajectories"][1];
  EXPECT_EQ(missing["status"], "no_solution");
  EXPECT_FALSE(missing.contains("end_point"));
  EXPECT_EQ(missing["requested"]["branch"], 99);
  EXPECT_EQ(result["status"], "no_solution");
  EXPECT_NE(result["message"].get<std::string>().find("1 of 2"), std::string::npos);
}

TEST(RunAnalysis, TrajectoriesStopAtTheRequestedCrossing) {
  json doc = Minimal("trajectories");
  doc["nu"] = {-0.05};
  doc["stop"] = {{"q_crossing", 1}};
  doc["integration"] = {{"sample_spacing_s", 0}};
  const json result = Document(Request(doc), {});
  EXPECT_EQ(result["status"], "ok");
  ASSERT_FALSE(result["trajectories"].empty());
  for (const json& t : result["trajectories"]) {
    EXPECT_EQ(t["termination"], "q_crossing");
    bool crossed = false;
    for (const json& e : t["events"]) crossed = crossed || (e["kind"] == "q_crossing" && e["crossing_index"] == 1);
    EXPECT_TRUE(crossed);
  }
}

TEST(RunAnalysis, DispersalWithoutSingularArcOmitsWhatDoesNotExist) {
  json doc = Minimal("dispersal");
  doc["game"]["evader"]["load_factor_max"] = 2.5;  // thesis ch. VII
  const json result = Document(Request(doc), {});
  EXPECT_EQ(result["status"], "no_solution");
  EXPECT_FALSE(result["message"].get<std::string>().empty());
  for (const char* key : {"nu_star", "x_ds", "lambda_t0", "lambda_t0_mirror", "singular_arc", "trajectories"}) {
    EXPECT_FALSE(result.contains(key)) << key;
  }
  EXPECT_GT(result["trajectories_integrated"].get<int>(), 0);
}

TEST(RunAnalysis, CvPartitionAtEqualSpeedsClaimsNoIntervalAndSaysWhy) {
  // Issue 12, a new user's case: pursuer 800 / evader 800 ft/s puts x_DS ahead of x_PB.
  json doc = Minimal("partition");
  doc["game"]["pursuer"]["speed_ft_s"] = 800;
  doc["game"]["evader"]["speed_ft_s"] = 800;
  const json result = Document(Request(doc), {});
  ASSERT_EQ(result["status"], "ok") << result["message"];
  EXPECT_NE(result["message"].get<std::string>().find("ahead of x_PB"), std::string::npos) << result["message"];
  const json& axis = result["p_axis"];
  EXPECT_FALSE(axis["interval_bounded_by_x_ds"].get<bool>());
  EXPECT_GT(axis["x_ds_p_ft"].get<double>(), axis["front_p_ft"].get<double>());
  for (const char* key : {"rear_p_ft", "crossings_outside_interval"}) EXPECT_FALSE(axis.contains(key)) << key;
  EXPECT_FALSE(result.contains("pq_projection"));
  for (const json& c : axis["crossings"]) EXPECT_FALSE(c["within_interval"].get<bool>());
}

TEST(RunAnalysis, CancelledBeforeStartReportsCancelled) {
  const CancelledRun cancelled;
  const RunContext& run = cancelled.run;
  const json result = Document(Request(Minimal("endpoints")), run);
  EXPECT_EQ(result["status"], "cancelled");
  const json dispersal = Document(Request(Minimal("dispersal")), run);
  EXPECT_EQ(dispersal["status"], "cancelled");
  EXPECT_FALSE(dispersal.contains("x_ds"));
}

TEST(RunAnalysis, ProgressIsMonotoneWithinZeroOne) {
  double last = 0.0;
  bool monotone = true;
  int calls = 0;
  RunContext run;
  run.on_progress = [&](double f) {
    monotone = monotone && f >= last && f <= 1.0;
    last = f;
    ++calls;
  };
  json doc = Minimal("trajectories");
  doc["nu"] = {-0.05, -0.5};
  doc["integration"] = {{"horizon_s", 5}};
  Document(Request(doc), run);
  EXPECT_GT(calls, 0);
  EXPECT_TRUE(monotone);
  EXPECT_CLOSE(last, 1.0, 1e-12);
}

// Reentrancy: concurrent calls (as the server's workers make them) give the
// single-threaded result bit for bit.
TEST(RunAnalysis, ConcurrentCallsMatchASingleCall) {
  const auto request = Request(Minimal("dispersal"));
  const std::string expected = DumpJson(Document(request, {}), -1);
  std::vector<std::string> results(4);
  std::vector<std::thread> threads;
  for (std::string& r : results) {
    threads.emplace_back([&request, &r] { r = DumpJson(Document(request, {}), -1); });
  }
  for (std::thread& t : threads) t.join();
  for (const std::string& r : results) EXPECT_EQ(r, expected);
}

}  // namespace
}  // namespace pkbarrier::api
