// The figures of merit of every result document (pkbarrier/api/summary.h; api/README.md
// "Summary"): each figure equals the one recomputed here, independently, from the rest of
// the full document (the p-axis fields, the heading band rows, the projection slice and the
// float32 value grid, the projection polygon, x_DS, the engagement's capture time); a
// figure the kind lacks is omitted and one not found is null.
#include "pkbarrier/api/summary.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api_test_util.h"
#include "level_set_requests.h"
#include "support/float32_values.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json Minimal(const std::string& kind) { return MinimalRequest(kind); }

// The area of the p–q projection from the document's projection slice: nodes ≤ 0 × ΔX·ΔY.
double ProjectionSliceArea(const json& doc) {
  std::size_t captured = 0;
  for (const json& row : doc["slices"]["projection"]["value"]) {
    for (const json& v : row) captured += v.get<double>() <= 0.0 ? 1 : 0;
  }
  return static_cast<double>(captured) * doc["grid"]["x_ft"]["spacing"].get<double>() *
         doc["grid"]["y_ft"]["spacing"].get<double>();
}

// The shoelace area of the document's pq_projection polygon.
double PolygonArea(const json& polygon) {
  double twice = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const json& a = polygon[i];
    const json& b = polygon[(i + 1) % n];
    twice += a["p_ft"].get<double>() * b["q_ft"].get<double>() - b["p_ft"].get<double>() * a["q_ft"].get<double>();
  }
  return 0.5 * std::abs(twice);
}

double MaxWidth(const json& rows) {
  double widest = -1.0;
  for (const json& r : rows) {
    if (r["width_rad"].is_number()) widest = std::max(widest, r["width_rad"].get<double>());
  }
  return widest;
}

// One band row per partition bin: the bin's centre and the spread of its crossings' headings.
void ExpectBandOfBins(const json& s, const json& bins) {
  ASSERT_EQ(s["heading_band_width_rad"].size(), bins.size());
  bool some = false;
  for (std::size_t i = 0; i < bins.size(); ++i) {
    const json& row = s["heading_band_width_rad"][i];
    EXPECT_NEAR(row["p_ft"].get<double>(), 0.5 * (bins[i]["p_min_ft"].get<double>() + bins[i]["p_max_ft"].get<double>()),
                1e-9);
    if (bins[i]["count"].get<int>() == 0) {
      EXPECT_TRUE(row["width_rad"].is_null());
    } else {
      some = true;
      EXPECT_NEAR(row["width_rad"].get<double>(),
                  bins[i]["heading_max_rad"].get<double>() - bins[i]["heading_min_rad"].get<double>(), 1e-12);
    }
  }
  EXPECT_TRUE(some);
  EXPECT_EQ(s["heading_band_max_width_rad"].get<double>(), MaxWidth(s["heading_band_width_rad"]));
}

void ExpectFiguresOfKind(const json& doc, AnalysisKind kind) {
  ASSERT_TRUE(doc.contains("summary")) << doc["kind"];
  for (const std::string& f : SummaryScalarFigures()) {
    EXPECT_EQ(doc["summary"].contains(f), KindHasFigure(kind, f)) << f;
  }
}

TEST(Summary, EndpointsAndTrajectoriesHaveNone) {
  json e = Minimal("endpoints");
  e["nu"] = {-0.05};
  EXPECT_FALSE(RunAnalysis(ParseOk(e), RunContext{}).contains("summary"));
  EXPECT_FALSE(EmptySummary(AnalysisKind::kTrajectories).has_value());
}

TEST(Summary, DispersalIsXdsAndNullWithoutIt) {
  const json ok = RunAnalysis(ParseOk(Minimal("dispersal")), RunContext{});
  ASSERT_EQ(ok["status"], "ok") << ok["message"];
  ExpectFiguresOfKind(ok, AnalysisKind::kDispersal);
  EXPECT_EQ(ok["summary"], json({{"x_ds_p_ft", ok["x_ds"]["p_ft"]}}));
  json none = Minimal("dispersal");
  none["game"]["evader"]["load_factor_max"] = 2.5;  // thesis ch. VII: no singular arc
  const json failed = RunAnalysis(ParseOk(none), RunContext{});
  ASSERT_EQ(failed["status"], "no_solution");
  EXPECT_EQ(failed["summary"], json({{"x_ds_p_ft", nullptr}}));
}

TEST(Summary, PartitionBoundedByXds) {
  const json doc = RunAnalysis(ParseOk(Minimal("partition")), RunContext{});
  ASSERT_EQ(doc["status"], "ok") << doc["message"];
  ExpectFiguresOfKind(doc, AnalysisKind::kPartition);
  const json& s = doc["summary"];
  const json& axis = doc["p_axis"];
  EXPECT_EQ(s["rear_p_ft"], axis["rear_p_ft"]);
  EXPECT_EQ(s["front_p_ft"], axis["front_p_ft"]);
  EXPECT_EQ(s["x_ds_p_ft"], doc["dispersal"]["x_ds"]["p_ft"]);
  EXPECT_EQ(s["rear_p_ft"], s["x_ds_p_ft"]);
  ASSERT_TRUE(doc.contains("pq_projection"));
  const double area = PolygonArea(doc["pq_projection"]);
  EXPECT_GT(area, 0.0);
  EXPECT_NEAR(s["pq_area_ft2"].get<double>(), area, 1e-9 * area);
  ExpectBandOfBins(s, axis["heading_band"]);
}

TEST(Summary, PartitionWithoutIntervalHasNoRearNorArea) {
  json d = Minimal("partition");
  d["game"]["pursuer"]["speed_ft_s"] = 800;  // x_DS ahead of x_PB (issue 12)
  d["game"]["evader"]["speed_ft_s"] = 800;
  const json doc = RunAnalysis(ParseOk(d), RunContext{});
  ASSERT_EQ(doc["status"], "ok") << doc["message"];
  const json& s = doc["summary"];
  EXPECT_TRUE(s["rear_p_ft"].is_null());
  EXPECT_TRUE(s["pq_area_ft2"].is_null());
  EXPECT_EQ(s["front_p_ft"], doc["p_axis"]["front_p_ft"]);
  EXPECT_EQ(s["x_ds_p_ft"], doc["p_axis"]["x_ds_p_ft"]);
  EXPECT_FALSE(s.contains("capture_volume_ft2_rad"));
}

TEST(Summary, VariableVelocityPartitionOfChapterVI) {
  std::ifstream file(PKB_TEST_DATA_DIR "/chapter6_partition.request.json");
  ASSERT_TRUE(file);
  const json doc = RunAnalysis(ParseOk(json::parse(file)), RunContext{});
  ASSERT_EQ(doc["status"], "ok") << doc["message"];
  ExpectFiguresOfKind(doc, AnalysisKind::kPartition);
  const json& s = doc["summary"];
  const json& axis = doc["p_axis"];
  EXPECT_EQ(s["x_ds_p_ft"], doc["dispersal"]["x_ds"]["p_ft"]);
  EXPECT_EQ(s["x_ds_p_ft"], axis["x_ds_p_ft"]);
  EXPECT_EQ(s["front_p_ft"], axis["front_p_ft"]);
  if (axis["interval_bounded_by_x_ds"].get<bool>()) {
    EXPECT_EQ(s["rear_p_ft"], axis["rear_p_ft"]);
    EXPECT_NEAR(s["pq_area_ft2"].get<double>(), PolygonArea(doc["pq_projection"]), 1e-6);
  } else {  // the chapter VI case: x_DS ahead of x_PB, no interval claimed
    EXPECT_TRUE(s["rear_p_ft"].is_null());
    EXPECT_TRUE(s["pq_area_ft2"].is_null());
  }
  ExpectBandOfBins(s, axis["heading_band"]);
}

TEST(Summary, VariableVelocitySimulateStartHasTheStartSpeeds) {
  json d = VvLevelSet("simulate");
  d["start"] = {{"x_ft", -3000.0}, {"y_ft", 0.0}, {"psi_rad", 0.0}};
  d["horizon_s"] = 5;
  const json doc = RunAnalysis(ParseOk(d), RunContext{});
  ASSERT_TRUE(doc["status"] == "ok" || doc["status"] == "out_of_domain") << doc["message"];
  const json& t = doc["summary"]["time_to_capture_s"];
  ASSERT_EQ(t.size(), 1u);
  json start = doc["request"]["start"];
  start["pursuer_speed_ft_s"] = doc["request"]["game"]["pursuer"]["speed_ft_s"];
  start["evader_speed_ft_s"] = doc["request"]["game"]["evader"]["speed_ft_s"];
  EXPECT_EQ(t[0]["start"], start);
  if (doc.value("outcome", "") == "captured") {
    EXPECT_EQ(t[0]["t_s"], doc["capture_time_s"]);
  } else {
    EXPECT_TRUE(t[0]["t_s"].is_null());
  }
}

TEST(Summary, CaptureRegionFromTheDocumentsGrids) {
  json d = Air3d("capture_region");
  d["output"] = {{"values", "base64_float32"}, {"isosurface", false}};
  const json doc = RunAnalysis(ParseOk(d), RunContext{});
  ASSERT_EQ(doc["status"], "ok") << doc["message"];
  ExpectFiguresOfKind(doc, AnalysisKind::kCaptureRegion);
  const json& s = doc["summary"];
  EXPECT_FALSE(s.contains("time_to_capture_s"));
  EXPECT_EQ(s["rear_p_ft"], doc["p_axis"]["rear_p_ft"]);
  EXPECT_EQ(s["front_p_ft"], doc["p_axis"]["front_p_ft"]);
  const json& band = doc["p_axis"]["heading_band"];
  ASSERT_FALSE(band.empty());
  ASSERT_EQ(s["heading_band_width_rad"].size(), band.size());
  for (std::size_t i = 0; i < band.size(); ++i) {
    EXPECT_EQ(s["heading_band_width_rad"][i]["p_ft"], band[i]["p_ft"]);
    EXPECT_NEAR(s["heading_band_width_rad"][i]["width_rad"].get<double>(),
                band[i]["heading_max_rad"].get<double>() - band[i]["heading_min_rad"].get<double>(), 1e-6);
  }
  EXPECT_EQ(s["heading_band_max_width_rad"].get<double>(), MaxWidth(s["heading_band_width_rad"]));
  const double area = ProjectionSliceArea(doc);
  EXPECT_GT(area, 0.0);
  EXPECT_DOUBLE_EQ(s["pq_area_ft2"].get<double>(), area);
  // The volume from the value grid: nodes with V ≤ 0 times the cell.
  const std::vector<float> values = testing::DecodeFloat32Values(doc["values"]);
  ASSERT_EQ(values.size(), doc["values"]["count"].get<std::size_t>());
  std::size_t captured = 0;
  for (float v : values) captured += v <= 0.0f ? 1 : 0;
  const json& g = doc["grid"];
  const double cell = g["x_ft"]["spacing"].get<double>() * g["y_ft"]["spacing"].get<double>() *
                      g["psi_rad"]["spacing"].get<double>();
  EXPECT_GT(captured, 0u);
  EXPECT_DOUBLE_EQ(s["capture_volume_ft2_rad"].get<double>(), static_cast<double>(captured) * cell);
  EXPECT_EQ(s["capture_volume_ft2_rad"], doc["capture_volume_ft2_rad"]);
}

TEST(Summary, CaptureRegionWithoutCaptureIsNull) {
  const CancelledRun cancelled;
  const RunContext& run = cancelled.run;
  const json doc = RunAnalysis(ParseOk(Air3d("capture_region")), run);
  ASSERT_EQ(doc["status"], "cancelled");
  EXPECT_EQ(doc["summary"], *EmptySummary(AnalysisKind::kCaptureRegion));
  for (const char* f : {"rear_p_ft", "pq_area_ft2", "capture_volume_ft2_rad", "heading_band_max_width_rad"}) {
    EXPECT_TRUE(doc["summary"][f].is_null()) << f;
  }
  EXPECT_EQ(doc["summary"]["heading_band_width_rad"], json::array());
}

TEST(Summary, SimulateIsTheTimeToCaptureFromItsStart) {
  json d = Air3d("simulate");
  d["start"] = {{"x_ft", 9.0}, {"y_ft", 0.5}, {"psi_rad", 3.0}};
  d["strategies"] = {{"pursuer", "optimal"}, {"evader", "hard_left"}};
  d["horizon_s"] = 10;
  const json doc = RunAnalysis(ParseOk(d), RunContext{});
  ASSERT_EQ(doc["status"], "ok") << doc["message"];
  ASSERT_EQ(doc["outcome"], "captured");
  ExpectFiguresOfKind(doc, AnalysisKind::kSimulate);
  const json& t = doc["summary"]["time_to_capture_s"];
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0]["start"], doc["request"]["start"]);
  EXPECT_EQ(t[0]["t_s"], doc["capture_time_s"]);
  EXPECT_EQ(ScalarFigure(doc["summary"], "time_to_capture_s"), doc["capture_time_s"].get<double>());
  // An escape: the start is kept, the time is null.
  d["strategies"] = {{"pursuer", "straight"}, {"evader", "straight"}};
  d["start"] = {{"x_ft", 15.0}, {"y_ft", 0.0}, {"psi_rad", 0.0}};
  d["horizon_s"] = 1;
  const json escaped = RunAnalysis(ParseOk(d), RunContext{});
  ASSERT_EQ(escaped["status"], "ok") << escaped["message"];
  ASSERT_EQ(escaped["outcome"], "escaped");
  EXPECT_EQ(escaped["summary"]["time_to_capture_s"][0]["start"], escaped["request"]["start"]);
  EXPECT_TRUE(escaped["summary"]["time_to_capture_s"][0]["t_s"].is_null());
  EXPECT_FALSE(ScalarFigure(escaped["summary"], "time_to_capture_s").has_value());
}

TEST(Summary, VariableVelocityCaptureRegionIsReadOnTheStartSpeedSlice) {
  const json doc = RunAnalysis(ParseOk(VvLevelSet("capture_region")), RunContext{});
  ASSERT_EQ(doc["status"], "ok") << doc["message"];
  const json& s = doc["summary"];
  EXPECT_EQ(s["capture_volume_ft2_rad"], doc["capture_volume_ft2_rad"]);
  EXPECT_DOUBLE_EQ(s["pq_area_ft2"].get<double>(), ProjectionSliceArea(doc));
  if (doc.contains("p_axis")) {
    EXPECT_EQ(s["rear_p_ft"], doc["p_axis"]["rear_p_ft"]);
    EXPECT_EQ(s["front_p_ft"], doc["p_axis"]["front_p_ft"]);
  } else {
    EXPECT_TRUE(s["rear_p_ft"].is_null());
  }
}

TEST(Summary, ScalarFigureReadsNumbersOnly) {
  const json s = {{"rear_p_ft", -5.5}, {"front_p_ft", nullptr}, {"time_to_capture_s", json::array()}};
  EXPECT_EQ(ScalarFigure(s, "rear_p_ft"), -5.5);
  EXPECT_FALSE(ScalarFigure(s, "front_p_ft").has_value());
  EXPECT_FALSE(ScalarFigure(s, "pq_area_ft2").has_value());
  EXPECT_FALSE(ScalarFigure(s, "time_to_capture_s").has_value());
  EXPECT_FALSE(ScalarFigure(nullptr, "rear_p_ft").has_value());
}

}  // namespace
}  // namespace pkbarrier::api
