// The level-set kinds capture_region and simulate: validation naming the field and rule,
// canonical form, and the result documents on small in-process requests.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/aircraft.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "api_test_util.h"
#include "level_set_requests.h"
#include "test_util.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

TEST(CaptureKinds, BadInputNamesTheFieldAndTheRule) {
  json d = Air3d("capture_region");
  d["grid"]["x_ft"]["nodes"] = 3;
  d["scheme"]["spatial"] = "weno7";
  d["scheme"]["cfl"] = 1.5;
  d["horizon_s"] = -1;
  d["probe"] = json::array({json::array({1, 2})});
  d["output"] = {{"values", "float64"}};
  const auto vs = Violations(d);
  EXPECT_TRUE(HasViolation(vs, "/grid/x_ft/nodes", "integer within [5, 1001]"));
  EXPECT_TRUE(HasViolation(vs, "/scheme/spatial", "one of: upwind1, eno2, eno3, weno5"));
  EXPECT_TRUE(HasViolation(vs, "/scheme/cfl", "(0, 1]"));
  EXPECT_TRUE(HasViolation(vs, "/horizon_s", "(0, 600]"));
  EXPECT_TRUE(HasViolation(vs, "/probe/0", "[x_ft, y_ft, psi_rad]"));
  EXPECT_TRUE(HasViolation(vs, "/output/values", "none, base64_float32"));
  // Too many nodes in all.
  json big = Air3d("capture_region");
  big["grid"] = {{"x_ft", {{"min", 0}, {"max", 1}, {"nodes", 1000}}},
                 {"y_ft", {{"min", 0}, {"max", 1}, {"nodes", 1000}}},
                 {"psi_nodes", 100}};
  EXPECT_TRUE(HasViolation(Violations(big), "/grid", "at most 4000000 nodes"));
  // A circle target needs a grid; δ and the circle belong to the level-set kinds only.
  json no_grid = Air3d("capture_region");
  no_grid.erase("grid");
  EXPECT_TRUE(HasViolation(Violations(no_grid), "/grid", "is required"));
  json partition = {{"kind", "partition"},
                    {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}},
                              {"target", {{"pk", 0.5}, {"boresight_tolerance_deg", 2}}}}}};
  EXPECT_TRUE(HasViolation(Violations(partition), "/game/target/boresight_tolerance_deg",
                           "only kinds capture_region and simulate"));
  partition["game"]["target"] = {{"type", "circle"}, {"radius_ft", 100}};
  EXPECT_TRUE(HasViolation(Violations(partition), "/game/target/type", "pk_contour"));
  json circle_pk = Air3d("capture_region");
  circle_pk["game"]["target"]["pk"] = 0.5;
  EXPECT_TRUE(HasViolation(Violations(circle_pk), "/game/target/pk", "a circle target has only type and radius_ft"));
  // A capture_region field is unknown to another kind, with the reason.
  json endpoints = {{"kind", "endpoints"},
                    {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}}},
                    {"grid", json::object()}};
  EXPECT_TRUE(HasViolation(Violations(endpoints), "/grid", "not used by kind endpoints"));
}

TEST(CaptureKinds, SimulateValidation) {
  json d = Air3d("simulate");
  d["start"] = {{"x_ft", 40.0}, {"y_ft", 0.0}, {"psi_rad", 0.0}};  // outside the grid
  d["strategies"] = {{"pursuer", "optimal"}, {"evader", "loop"}};
  d["step_s"] = 0.0;
  const auto vs = Violations(d);
  EXPECT_TRUE(HasViolation(vs, "/strategies/evader", "one of: optimal, hard_left"));
  EXPECT_TRUE(HasViolation(vs, "/step_s", "[0.0001, 1]"));
  json outside = Air3d("simulate");
  outside["start"] = {{"x_ft", 40.0}, {"y_ft", 0.0}, {"psi_rad", 0.0}};
  EXPECT_TRUE(HasViolation(Violations(outside), "/start", "inside the value function's grid"));
  json missing = Air3d("simulate");
  EXPECT_TRUE(HasViolation(Violations(missing), "/start", "is required"));
  json no_region = Air3d("simulate");
  no_region.erase("capture_region");
  no_region["start"] = {{"x_ft", 10.0}, {"y_ft", 0.0}, {"psi_rad", 3.0}};
  EXPECT_TRUE(HasViolation(Violations(no_region), "/capture_region", "is required with an optimal strategy"));
  // Without an optimal strategy no value function is needed, and none enters the cache key.
  no_region["strategies"] = {{"pursuer", "pure_pursuit"}, {"evader", "straight"}};
  const Parsed r = ParseOk(no_region);
  EXPECT_FALSE(Canonicalize(r).contains("capture_region"));
}

TEST(CaptureKinds, CanonicalFormReparsesToItself) {
  for (const char* kind : {"capture_region", "simulate"}) {
    json d = Air3d(kind);
    if (std::string(kind) == "simulate") d["start"] = {{"x_ft", 10.0}, {"y_ft", 0.0}, {"psi_rad", 3.0}};
    const json canonical = Canonicalize(ParseOk(d));
    EXPECT_EQ(Canonicalize(ParseOk(canonical)), canonical) << kind;
    EXPECT_EQ(canonical["game"]["target"], json({{"type", "circle"}, {"radius_ft", 5.0}}));
  }
  // A narrowed ψ range keeps its degrees exactly (deg → rad → deg would not round-trip).
  json narrowed = Air3d("capture_region");
  narrowed["grid"]["psi_deg"] = {{"min", -71.3}, {"max", 83.7}};
  const json canonical_narrowed = Canonicalize(ParseOk(narrowed));
  EXPECT_EQ(canonical_narrowed["grid"]["psi_deg"]["min"], -71.3);
  EXPECT_EQ(Canonicalize(ParseOk(canonical_narrowed)), canonical_narrowed);
  // The pk target of the level-set kinds names its type and δ (default 2°).
  json pk = {{"kind", "capture_region"},
             {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}, {"target", {{"pk", 0.5}}}}}};
  const json canonical = Canonicalize(ParseOk(pk));
  EXPECT_EQ(canonical["game"]["target"]["type"], "pk_contour");
  EXPECT_EQ(canonical["game"]["target"]["boresight_tolerance_deg"], 2.0);
  EXPECT_EQ(canonical["grid"]["psi_nodes"], 360);
  EXPECT_EQ(Canonicalize(ParseOk(canonical)), canonical);
}

TEST(CaptureKinds, CaptureRegionResultDocument) {
  json d = Air3d("capture_region");
  d["probe"] = json::array({json::array({0.0, 0.0, 1.0}), json::array({19.0, 9.0, 0.0})});
  d["slices"] = {{"psi_deg", {0, 180}}};
  d["output"] = {{"values", "base64_float32"}};
  const Parsed r = ParseOk(d);
  AnalysisIntermediates produced;
  const json out = RunAnalysisWith(r, RunContext{}, AnalysisIntermediates{}, &produced);
  ASSERT_EQ(out["status"], "ok") << out["message"];
  ASSERT_TRUE(Held<capture::CaptureRegion>(produced.value_function));
  EXPECT_EQ(out["game"]["pursuer"]["turn_rate_max_rad_s"], 1.0);
  EXPECT_EQ(out["grid"]["psi_rad"]["nodes"], 24);
  EXPECT_TRUE(out["grid"]["psi_rad"]["periodic"].get<bool>());
  // The capture circle's own stretch of the p axis (X ∈ [−5, 5], p = X) is captured.
  ASSERT_TRUE(out.contains("p_axis"));
  EXPECT_LE(out["p_axis"]["rear_p_ft"].get<double>(), -5.0 + 1.0);
  EXPECT_GE(out["p_axis"]["front_p_ft"].get<double>(), 5.0 - 1.0);
  EXPECT_FALSE(out["p_axis"]["heading_band"].empty());
  // Slices: rows × columns as documented.
  EXPECT_EQ(out["slices"]["q0"]["value"].size(), 24u);
  EXPECT_EQ(out["slices"]["q0"]["value"][0].size(), 27u);
  ASSERT_EQ(out["slices"]["psi"].size(), 2u);
  EXPECT_EQ(out["slices"]["psi"][1]["value"].size(), 21u);
  EXPECT_EQ(out["slices"]["projection"]["value"][0].size(), 27u);
  // Mesh and values.
  const json& mesh = out["isosurface"];
  EXPECT_GT(mesh["triangle_count"].get<int>(), 100);
  EXPECT_EQ(mesh["triangles"].size(), mesh["triangle_count"].get<std::size_t>());
  for (const json& t : mesh["triangles"]) {
    for (const json& i : t) EXPECT_LT(i.get<std::size_t>(), mesh["vertices"].size());
  }
  EXPECT_EQ(out["values"]["count"], 27 * 21 * 24);
  EXPECT_EQ(out["values"]["data"].get<std::string>().size(), (27u * 21u * 24u * 4u + 2u) / 3u * 4u);
  // The circle's capture set on this grid: inside the (X, Y) box, ψ periodic (no faces).
  EXPECT_EQ(out["grid_edges_reached"], json::array());
  EXPECT_FALSE(out.contains("grid_edges_reached_5d")) << "a constant-velocity document has no 5-D grid";
  // Probes: the centre of the circle is captured, a far corner heading away is not.
  EXPECT_LT(out["probe_values"][0].get<double>(), 0.0);
  EXPECT_GT(out["probe_values"][1].get<double>(), 0.0);
  // Given the intermediate, the same document without recomputing.
  AnalysisIntermediates given;
  given.value_function = produced.value_function;
  EXPECT_EQ(RunAnalysisWith(r, RunContext{}, given, nullptr), out);
}

// A window that cuts the capture set: the faces it reaches are named, in the document and
// in the message (a narrowed grid is sound only while none is).
TEST(CaptureKinds, AGridThatCutsTheCaptureSetNamesTheFacesReached) {
  json d = Air3d("capture_region");
  d["grid"]["y_ft"] = {{"min", -3}, {"max", 3}, {"nodes", 7}};
  d["grid"]["psi_nodes"] = 12;
  const json out = RunAnalysis(ParseOk(d), RunContext{});
  ASSERT_EQ(out["status"], "ok") << out["message"];
  const json& edges = out["grid_edges_reached"];
  EXPECT_NE(std::find(edges.begin(), edges.end(), "y_min"), edges.end()) << edges;
  EXPECT_NE(std::find(edges.begin(), edges.end(), "y_max"), edges.end()) << edges;
  EXPECT_EQ(std::find(edges.begin(), edges.end(), "psi_min"), edges.end()) << "psi is periodic: no faces";
  EXPECT_NE(out["message"].get<std::string>().find("reaches the grid's edge ("), std::string::npos) << out["message"];
  EXPECT_NE(out["message"].get<std::string>().find("y_min, y_max"), std::string::npos) << out["message"];
}

// The VV document names the faces of the whole 5-D grid its capture set reaches (at any
// speeds), besides the slice's: each named face has a captured node and each unnamed one
// none (the minimum of V over every face, read here from the core object), in grid order
// V_p, V_e, X, Y, ψ; and every face the slice reaches is among them, since the slice is a
// convex combination of speed nodes.
TEST(CaptureKinds, VariableVelocityNamesTheFacesOfTheWhole5dGridReached) {
  const Parsed r = ParseOk(VvLevelSet("capture_region"));
  AnalysisIntermediates produced;
  const json out = RunAnalysisWith(r, RunContext{}, AnalysisIntermediates{}, &produced);
  ASSERT_EQ(out["status"], "ok") << out["message"];
  const capture::VvCaptureRegion& vv = *Held<capture::VvCaptureRegion>(produced.value_function);
  const char* const axes[] = {"pursuer_speed", "evader_speed", "x", "y", "psi"};
  ASSERT_EQ(vv.grid.dims(), 5);
  std::vector<std::string> expected;
  for (int d = 0; d < 5; ++d) {
    if (vv.grid.axis(d).boundary == levelset::BoundaryKind::kPeriodic) continue;  // no faces
    for (bool upper : {false, true}) {
      double face_min = std::numeric_limits<double>::infinity();
      for (std::size_t flat = 0; flat < vv.values.size(); ++flat) {
        const int i = vv.grid.MultiIndex(flat)[static_cast<std::size_t>(d)];
        if (i == (upper ? vv.grid.nodes(d) - 1 : 0)) face_min = std::min(face_min, vv.values[flat]);
      }
      if (face_min <= 0.0) expected.push_back(std::string(axes[d]) + (upper ? "_max" : "_min"));
    }
  }
  EXPECT_EQ(out["grid_edges_reached_5d"], json(expected));
  // The test discriminates: on this grid some faces are reached and some are not.
  EXPECT_FALSE(expected.empty());
  EXPECT_LT(expected.size(), 10u) << json(expected);
  for (const json& face : out["grid_edges_reached"]) {
    EXPECT_NE(std::find(expected.begin(), expected.end(), face.get<std::string>()), expected.end()) << face;
  }
}

TEST(CaptureKinds, SimulateResultDocumentAndSharedValueFunction) {
  json d = Air3d("simulate");
  d["start"] = {{"x_ft", 9.0}, {"y_ft", 0.5}, {"psi_rad", kPi}};
  d["strategies"] = {{"pursuer", "optimal"}, {"evader", "hard_left"}};
  d["horizon_s"] = 10;
  const Parsed r = ParseOk(d);
  AnalysisIntermediates produced;
  const json out = RunAnalysisWith(r, RunContext{}, AnalysisIntermediates{}, &produced);
  ASSERT_EQ(out["status"], "ok") << out["message"];
  EXPECT_EQ(out["outcome"], "captured");
  EXPECT_GT(out["capture_time_s"].get<double>(), 0.0);
  EXPECT_LT(out["value_function"]["start_value"].get<double>(), 0.0);
  const json& traj = out["trajectory"];
  const std::size_t n = traj["t_s"].size();
  EXPECT_GT(n, 2u);
  EXPECT_EQ(traj["ebody"]["x_ft"].size(), n);
  EXPECT_EQ(traj["earth"]["evader"]["heading_rad"].size(), n);
  EXPECT_EQ(traj["controls"]["evader_turn_rate_rad_s"][0], 1.0);  // hard left
  // The value function is that of the capture_region request it depends on.
  const Parsed region_request = DependencyOf(r, IntermediateSlot::kValueFunction);
  EXPECT_EQ(region_request.kind, AnalysisKind::kCaptureRegion);
  AnalysisIntermediates region_produced;
  (void)RunAnalysisWith(region_request, RunContext{}, AnalysisIntermediates{}, &region_produced);
  EXPECT_EQ(Held<capture::CaptureRegion>(region_produced.value_function)->values, Held<capture::CaptureRegion>(produced.value_function)->values);
  AnalysisIntermediates given;
  given.value_function = region_produced.value_function;
  EXPECT_EQ(RunAnalysisWith(r, RunContext{}, given, nullptr), out);
}


TEST(CaptureKinds, VariableVelocityValidation) {
  // Speed axes belong to the variable-velocity model only.
  json cv = Air3d("capture_region");
  cv["grid"]["pursuer_speed_ft_s"] = {{"min", 4}, {"max", 6}, {"nodes", 5}};
  EXPECT_TRUE(HasViolation(Violations(cv), "/grid/pursuer_speed_ft_s", "only the variable_velocity model has speed axes"));
  json d = VvLevelSet("capture_region");
  d["grid"]["pursuer_speed_ft_s"] = {{"min", 200}, {"max", 1000}, {"nodes", 3}};
  d["grid"]["evader_speed_ft_s"]["min"] = 950;
  auto vs = Violations(d);
  EXPECT_TRUE(HasViolation(vs, "/grid/pursuer_speed_ft_s/min", "within the aircraft model's speed domain"));
  EXPECT_TRUE(HasViolation(vs, "/grid/pursuer_speed_ft_s/max", "within the aircraft model's speed domain"));
  EXPECT_TRUE(HasViolation(vs, "/grid/pursuer_speed_ft_s/nodes", "integer within [5, 1001]"));
  EXPECT_TRUE(HasViolation(vs, "/grid/evader_speed_ft_s/min", "within the aircraft model's speed domain"));
  // min < max.
  json inverted = VvLevelSet("capture_region");
  inverted["grid"]["evader_speed_ft_s"] = {{"min", 800}, {"max", 700}, {"nodes", 5}};
  EXPECT_TRUE(HasViolation(Violations(inverted), "/grid/evader_speed_ft_s/min", "min must be < max"));
  // The start speed must lie on the speed axis, for both kinds.
  json outside = With(VvLevelSet("capture_region"), "/game/evader/speed_ft_s", 640);
  EXPECT_TRUE(HasViolation(Violations(outside), "/game/evader/speed_ft_s",
                           "must lie within /grid/evader_speed_ft_s [650, 900] ft/s: with variable_velocity it is the start speed"));
  json sim = With(VvLevelSet("simulate"), "/game/pursuer/speed_ft_s", 690);
  sim["start"] = {{"x_ft", -6000}, {"y_ft", 0}, {"psi_rad", 0}};
  EXPECT_TRUE(HasViolation(Violations(sim), "/game/pursuer/speed_ft_s", "/capture_region/grid/pursuer_speed_ft_s [700, 930]"));
  // Without an optimal strategy there is no value function, and any valid speed is a start.
  sim["strategies"] = {{"pursuer", "pure_pursuit"}, {"evader", "hard_left"}};
  EXPECT_TRUE(Parse(sim).has_value());
  // The node budget counts the speed axes.
  json big = VvLevelSet("capture_region");
  big["grid"]["x_ft"]["nodes"] = 101;
  big["grid"]["y_ft"]["nodes"] = 101;
  big["grid"]["pursuer_speed_ft_s"]["nodes"] = 21;
  EXPECT_TRUE(HasViolation(Violations(big), "/grid", "pursuer_speed_ft_s.nodes * evader_speed_ft_s.nodes = 20350995"));
}

TEST(CaptureKinds, VariableVelocityDefaultsAndCanonicalForm) {
  json d = VvLevelSet("capture_region");
  d.erase("grid");
  d["game"]["target"].erase("boresight_tolerance_deg");
  const Parsed r = ParseOk(d);
  const capture::VvCaptureGridSpec defaults;
  const CaptureComputationRequest& c = r.capture_region.computation;
  EXPECT_EQ(r.game.model, VelocityModel::kVariable);
  EXPECT_EQ(c.grid.position_heading.x_nodes, defaults.position_heading.x_nodes);
  EXPECT_EQ(c.grid.pursuer_speed_nodes, defaults.pursuer_speed_nodes);
  // δ defaults to 10°, at least two ψ cells of the default grid (3.33°: three cells; the CV 2°
  // would leak on it); given, it is kept.
  EXPECT_EQ(r.game.target.boresight_tolerance_deg, kVvDefaultBoresightToleranceDeg);
  EXPECT_EQ(c.grid.position_heading.psi_nodes, 55);
  const double psi_cell_rad = (c.grid.position_heading.psi_max_rad - c.grid.position_heading.psi_min_rad) /
                              (c.grid.position_heading.psi_nodes - 1);
  EXPECT_GE(kVvDefaultBoresightToleranceDeg * kPi / 180.0, 2.0 * psi_cell_rad);
  EXPECT_EQ(ParseOk(VvLevelSet("capture_region")).game.target.boresight_tolerance_deg, 10.0);
  json with_delta = VvLevelSet("capture_region");
  with_delta["game"]["target"]["boresight_tolerance_deg"] = 12.5;
  EXPECT_EQ(ParseOk(with_delta).game.target.boresight_tolerance_deg, 12.5);
  EXPECT_EQ(ParseOk(Air3d("capture_region")).game.target.boresight_tolerance_deg, 2.0);
  // The default speed axes are the aircraft's speed domain at the altitude.
  const AircraftModel f4(AircraftParameters{}, 20000.0);
  EXPECT_EQ(c.grid.pursuer_speed_min_ft_s, f4.MinSpeed());
  EXPECT_EQ(c.grid.evader_speed_max_ft_s, f4.MaxSpeed());
  const json canonical = Canonicalize(r);
  EXPECT_EQ(canonical["grid"]["pursuer_speed_ft_s"]["min"], f4.MinSpeed());
  EXPECT_EQ(canonical["grid"]["evader_speed_ft_s"]["nodes"], defaults.evader_speed_nodes);
  EXPECT_EQ(Canonicalize(ParseOk(canonical)), canonical);
  const json sim_canonical = Canonicalize(ParseOk(With(VvLevelSet("simulate"), "/start", {{"x_ft", -6000}, {"y_ft", 0}, {"psi_rad", 0}})));
  EXPECT_EQ(Canonicalize(ParseOk(sim_canonical)), sim_canonical);
  // The CV canonical form has no speed axes.
  EXPECT_FALSE(Canonicalize(ParseOk(Air3d("capture_region")))["grid"].contains("pursuer_speed_ft_s"));
}

TEST(CaptureKinds, VariableVelocityDocumentsShareOneValueFunction) {
  json d = VvLevelSet("capture_region");
  d["probe"] = json::array({json::array({-6000, 0, 0}), json::array({-3000, 500, 0.1})});
  d["output"]["values"] = "base64_float32";
  const Parsed r = ParseOk(d);
  AnalysisIntermediates produced;
  const json out = RunAnalysisWith(r, RunContext{}, AnalysisIntermediates{}, &produced);
  ASSERT_EQ(out["status"], "ok") << out["message"];
  EXPECT_EQ(out["model"], "variable_velocity");
  ASSERT_TRUE(Held<capture::VvCaptureRegion>(produced.value_function));
  EXPECT_FALSE(Held<capture::CaptureRegion>(produced.value_function));
  const capture::VvCaptureRegion& vv = *Held<capture::VvCaptureRegion>(produced.value_function);
  EXPECT_EQ(out["grid"]["pursuer_speed_ft_s"]["nodes"], 5);
  EXPECT_EQ(out["grid"]["evader_speed_ft_s"]["min"], 650.0);
  EXPECT_EQ(out["values"]["count"], vv.values.size());
  EXPECT_EQ(vv.values.size(), 5u * 5u * 11u * 13u * 19u);
  EXPECT_EQ(out["slice_speeds"]["pursuer_ft_s"], 850.0);
  // The probes are the 5-D value function at the start speeds.
  for (std::size_t i = 0; i < 2; ++i) {
    const json& x = d["probe"][i];
    EXPECT_DOUBLE_EQ(out["probe_values"][i].get<double>(),
                     vv.ValueAt(x[0].get<double>(), x[1].get<double>(), x[2].get<double>(), 850.0, 780.0));
  }
  ASSERT_TRUE(out.contains("p_axis"));
  EXPECT_LT(out["p_axis"]["rear_p_ft"].get<double>(), out["p_axis"]["front_p_ft"].get<double>());
  // The game block is read at the start speeds: P's turn limit at 850 ft/s is the pilot's 5 g.
  EXPECT_NEAR(out["game"]["pursuer"]["load_factor_max"].get<double>(), 5.0, 1e-12);

  // A simulate from other start speeds on the same grid depends on the same value function.
  json s = VvLevelSet("simulate");
  s["game"]["pursuer"]["speed_ft_s"] = 800;
  s["start"] = {{"x_ft", -6000}, {"y_ft", 800}, {"psi_rad", 0.2}};
  s["strategies"] = {{"pursuer", "optimal"}, {"evader", "hard_left"}};
  s["horizon_s"] = 3;
  const Parsed sr = ParseOk(s);
  EXPECT_EQ(Canonicalize(DependencyOf(sr, IntermediateSlot::kValueFunction)),
            Canonicalize(DependencyOf(r, IntermediateSlot::kValueFunction)));
  AnalysisIntermediates sim_produced;
  const json sim = RunAnalysisWith(sr, RunContext{}, AnalysisIntermediates{}, &sim_produced);
  ASSERT_TRUE(Held<capture::VvCaptureRegion>(sim_produced.value_function));
  EXPECT_EQ(Held<capture::VvCaptureRegion>(sim_produced.value_function)->values, vv.values);
  EXPECT_EQ(RunAnalysisWith(sr, RunContext{}, produced, nullptr), sim);
  ASSERT_TRUE(sim["status"] == "ok" || sim["status"] == "out_of_domain") << sim["message"];
  const json& traj = sim["trajectory"];
  const std::size_t n = traj["t_s"].size();
  ASSERT_GT(n, 2u);
  ASSERT_EQ(traj["speeds"]["pursuer_ft_s"].size(), n);
  EXPECT_EQ(traj["speeds"]["pursuer_ft_s"][0], 800.0);
  EXPECT_EQ(traj["speeds"]["evader_ft_s"][0], 780.0);
  // E in a 4.4 g turn at full thrust bleeds speed: its drag exceeds its thrust.
  EXPECT_LT(traj["speeds"]["evader_ft_s"][n - 1].get<double>(), 780.0 - 10.0);
  EXPECT_NEAR(sim["value_function"]["start_value"].get<double>(), vv.ValueAt(-6000, 800, 0.2, 800, 780), 1e-9);
  // The CV documents carry no speeds.
  json cv = Air3d("simulate");
  cv["start"] = {{"x_ft", 9.0}, {"y_ft", 0.5}, {"psi_rad", kPi}};
  cv["strategies"] = {{"pursuer", "hard_left"}, {"evader", "straight"}};
  EXPECT_FALSE(RunAnalysis(ParseOk(cv), RunContext{})["trajectory"].contains("speeds"));
}

}  // namespace
}  // namespace pkbarrier::api
