// Re-runs tests/data/chapter5_*.request.json and compares key numbers with the golden
// results next to them (regenerate with tools/regenerate_golden.sh after an intended
// change of the numerics, and review the diff).
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "test_util.h"

namespace pkbarrier::testing {
namespace {

using nlohmann::json;

// Relative tolerance against the golden values. CVODE runs at rtol 1e-10 and the Brent
// searches stop at 1e-13 in ν and 1e-11 s in the dwell, so on one machine the results
// repeat to ~1e-9 relative (bit-for-bit, in practice). 1e-7 leaves two orders of
// magnitude for libm differences (sin/cos/atan2 last-bit differences amplified through
// the root finders) across machines and compilers, while still catching any change
// of the numerics that matters (the thesis quotes 2–3 digits).
constexpr double kGoldenRelativeTolerance = 1e-7;

// |actual − golden| ≤ kGoldenRelativeTolerance · max(|golden|, scale). `scale` is the
// magnitude of the quantity's vector, for components that are near zero by construction
// (q at a q = 0 crossing, the co-heading relative heading at x_DS).
void ExpectGoldenClose(const json& actual, const json& golden, double scale, const std::string& what) {
  ASSERT_TRUE(actual.is_number()) << what << ": " << actual;
  ASSERT_TRUE(golden.is_number()) << what << ": " << golden;
  const double g = golden.get<double>();
  EXPECT_TRUE(IsClose(actual.get<double>(), g, kGoldenRelativeTolerance * std::max(std::abs(g), scale))) << what;
}

double MaxAbs(const json& array) {
  double m = 0.0;
  for (const json& v : array) m = std::max(m, std::abs(v.get<double>()));
  return m;
}

void ExpectGoldenVector(const json& actual, const json& golden, const std::string& what) {
  ASSERT_EQ(actual.size(), golden.size()) << what;
  const double scale = MaxAbs(golden);
  for (std::size_t i = 0; i < golden.size(); ++i) {
    ExpectGoldenClose(actual[i], golden[i], scale, what + "[" + std::to_string(i) + "]");
  }
}

void ExpectGoldenXds(const json& actual, const json& golden) {
  const double position_scale = std::abs(golden["p_ft"].get<double>());
  ExpectGoldenClose(actual["p_ft"], golden["p_ft"], position_scale, "x_ds.p_ft");
  ExpectGoldenClose(actual["q_ft"], golden["q_ft"], position_scale, "x_ds.q_ft");
  ExpectGoldenClose(actual["relative_heading_rad"], golden["relative_heading_rad"], M_PI, "x_ds.relative_heading_rad");
  ExpectGoldenClose(actual["t0_s"], golden["t0_s"], 0.0, "x_ds.t0_s");
  ExpectGoldenVector(actual["state"], golden["state"], "x_ds.state");
}

json Golden(const std::string& name) {
  const std::string text = ReadFile(DataFile(name));
  EXPECT_FALSE(text.empty()) << "missing " << name << ": run tools/regenerate_golden.sh";
  return text.empty() ? json::object() : json::parse(text);
}

TEST(Golden, ChapterFiveDispersal) {
  const json golden = Golden("chapter5_dispersal.golden.json");
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter5_dispersal.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["status"], golden["status"]);
  EXPECT_EQ(r["request"], golden["request"]);
  EXPECT_EQ(r["schema_version"], golden["schema_version"]);
  ExpectGoldenClose(r["nu_star"], golden["nu_star"], 0.0, "nu_star");
  ExpectGoldenClose(r["dwell_s"], golden["dwell_s"], 0.0, "dwell_s");
  EXPECT_EQ(r["exit_sign"], golden["exit_sign"]);
  ExpectGoldenXds(r["x_ds"], golden["x_ds"]);
  ExpectGoldenVector(r["lambda_t0"], golden["lambda_t0"], "lambda_t0");
  ExpectGoldenVector(r["lambda_t0_mirror"], golden["lambda_t0_mirror"], "lambda_t0_mirror");
}

TEST(Golden, ChapterFivePartition) {
  const json golden = Golden("chapter5_partition.golden.json");
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter5_partition.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["status"], golden["status"]);
  EXPECT_EQ(r["request"], golden["request"]);
  ExpectGoldenClose(r["p_axis"]["rear_p_ft"], golden["p_axis"]["rear_p_ft"], 0.0, "p_axis.rear_p_ft");
  ExpectGoldenClose(r["p_axis"]["front_p_ft"], golden["p_axis"]["front_p_ft"], 0.0, "p_axis.front_p_ft");
  ExpectGoldenClose(r["dispersal"]["nu_star"], golden["dispersal"]["nu_star"], 0.0, "dispersal.nu_star");
  ExpectGoldenXds(r["dispersal"]["x_ds"], golden["dispersal"]["x_ds"]);
  ExpectGoldenVector(r["dispersal"]["lambda_t0"], golden["dispersal"]["lambda_t0"], "dispersal.lambda_t0");
  ExpectGoldenClose(r["bup_circle"]["radius_ft"], golden["bup_circle"]["radius_ft"], 0.0, "bup_circle.radius_ft");
}

}  // namespace
}  // namespace pkbarrier::testing
