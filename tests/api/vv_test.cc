// game.model "variable_velocity" (thesis ch. VI; docs/VARIABLE_VELOCITY.md): validation
// of the aircraft fields and the kinds, the canonical form, and RunAnalysis of the three
// VV kinds, including the reduction (thrust and drag zero: V̇ ≡ 0) to the CV documents.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/vv/game.h"
#include "api_test_util.h"
#include "test_util.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

// The reduction runs the 6-state VV integrator against the 4-state CV one at rtol 1e-10:
// their step sequences differ, so over trajectories of up to ~5e4 ft of travel they agree
// to ~rtol × path (measured here: ≤ 3.4e-5 ft, 7.6e-9 rad,
// 1.1e-8 in λ3, λ4). These are core's vv_backward_test bounds for the same comparison.
constexpr double kReductionPositionToleranceFt = 1e-4;
constexpr double kReductionHeadingToleranceRad = 1e-7;
constexpr double kReductionCostateTolerance = 1e-7;
// The VV x_DS by reduction: core's vv_dispersal_test measured |Δp| < 1e-6 ft and
// λ(t0) within 1.2e-10 of the CV x_DS.
constexpr double kReductionXdsToleranceFt = 1e-5;
constexpr double kReductionXdsCostateTolerance = 1e-9;
// t0 of that crossing: the states differ by ~1e-6 ft at closing speeds of ~1e3 ft/s.
constexpr double kReductionXdsTimeToleranceS = 1e-9;
// Chapter VI x_DS (docs/VARIABLE_VELOCITY.md §5: p = 11,898.6 ft, quoted to 0.1 ft, with a
// coarser ν grid here than there; Brent refines ν to 1e-12 either way).
constexpr double kChapterSixXdsToleranceFt = 0.1;
constexpr double kChapterSixSpeedToleranceFtS = 0.01;  // V_p 592.86, V_e 598.67, quoted to 0.01
// |H| along extremals at rtol 1e-10 (core tests: ≤ 1.4e-10 of H's term scale ≈ 1).
constexpr double kHamiltonianTolerance = 1e-8;
// M = V / a(h): the same division in core and here.
constexpr double kMachTolerance = 1e-12;

json Vv(const std::string& kind) {
  return {{"kind", kind},
          {"game",
           {{"model", "variable_velocity"},
            {"pursuer", {{"speed_ft_s", 850}}},
            {"evader", {{"speed_ft_s", 780}}}}}};
}

json Cv(const std::string& kind) {
  json doc = Vv(kind);
  doc["game"].erase("model");
  return doc;
}

// V̇ ≡ 0: no thrust law, no drag polar (the lift fit and pilot limit stay: u_max(V)).
json NoSpeedDynamics() {
  return {{"cd0", 0}, {"k1", 0}, {"k2", 0}, {"thrust_a_lb", 0}, {"thrust_b_lb_per_ft", 0}, {"thrust_c_lb_per_ft_s", 0}};
}

json Reduced(const std::string& kind) {
  json doc = Vv(kind);
  doc["game"]["pursuer"]["aircraft"] = NoSpeedDynamics();
  doc["game"]["evader"]["aircraft"] = NoSpeedDynamics();
  return doc;
}

// ---- validation ---------------------------------------------------------------------------

TEST(VvRequest, EveryKindAcceptsTheModel) {
  for (const char* kind : {"endpoints", "trajectories", "dispersal", "partition", "capture_region", "simulate"}) {
    json doc = Vv(kind);
    if (std::string(kind) == "simulate") doc["start"] = {{"x_ft", -6000}, {"y_ft", 0}, {"psi_rad", 0}};
    const Parsed r = ParseOk(doc);
    EXPECT_EQ(r.game.model, VelocityModel::kVariable) << kind;
    EXPECT_EQ(r.resolved->model().velocity_model(), VelocityModel::kVariable) << kind;
  }
}

// The level-set kinds' own rules and documents: tests/api/capture_kinds_test.cc (VariableVelocity*).
TEST(VvRequest, AnUnknownModelIsRejectedAtGameModel) {
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), "/game/model", "supersonic")), "/game/model",
                           "must be \"constant_velocity\" or \"variable_velocity\""));
}

TEST(VvRequest, TheChapterSixDefaultsResolveToChapterSixGame) {
  const Parsed r = ParseOk(Vv("endpoints"));
  const GameModel& g = r.resolved->model();
  const VvGame expected = ChapterSixGame();
  const nlohmann::json resolved = g.GameJson(AnalysisKind::kEndpoints, r.game);
  EXPECT_EQ(resolved["pursuer"]["speed_tf_ft_s"], expected.pursuer_speed_tf_ft_s);
  EXPECT_EQ(resolved["evader"]["speed_tf_ft_s"], expected.evader_speed_tf_ft_s);
  EXPECT_EQ(g.terminal_game().target.semi_minor_ft, expected.target.semi_minor_ft);
  for (const AircraftModel* a : {&g.aircraft(Player::kPursuer), &g.aircraft(Player::kEvader)}) {
    EXPECT_EQ(a->A3(), expected.pursuer.aircraft().A3());
    EXPECT_EQ(a->A4(), expected.pursuer.aircraft().A4());
    EXPECT_EQ(a->A5(), expected.pursuer.aircraft().A5());
    EXPECT_EQ(a->Thrust(850.0), expected.pursuer.Thrust(850.0));
  }
  // The resolved game's end-point game is the CV game at the end speeds (the VV end points).
  const CvGame cv = ResolveGame(r);
  const CvGame terminal = TerminalCvGame(expected);
  EXPECT_EQ(cv.pursuer_u_max, terminal.pursuer_u_max);
  EXPECT_EQ(cv.evader_u_max, terminal.evader_u_max);
}

TEST(VvRequest, EveryAircraftFieldIsReadAndValidated) {
  json a = {{"weight_lb", 40000},
            {"wing_area_ft2", 500},
            {"pilot_load_limit", 6},
            {"cd0", 0.02},
            {"k1", 0.1},
            {"k2", 0.3},
            {"thrust_a_lb", 20000},
            {"thrust_b_lb_per_ft", -0.6},
            {"thrust_c_lb_per_ft_s", 15},
            {"lift_n0", 0.2},
            {"lift_slope_per_ft_s", 0.015},
            {"lift_slope_altitude_per_kft", 0.0003},
            {"lift_reference_speed_ft_s", 240},
            {"max_mach", 0.92}};
  const Parsed r = ParseOk(With(Vv("endpoints"), "/game/evader/aircraft", a));
  const AircraftParameters& p = r.game.evader.aircraft;
  EXPECT_EQ(p.cd0, 0.02);
  EXPECT_EQ(p.k2, 0.3);
  EXPECT_EQ(p.thrust_b_lb_per_ft, -0.6);
  EXPECT_EQ(p.thrust_c_lb_per_ft_s, 15.0);
  EXPECT_EQ(p.lift_reference_speed_ft_s, 240.0);
  EXPECT_EQ(p.max_mach, 0.92);
  EXPECT_EQ(r.game.pursuer.aircraft.cd0, AircraftParameters{}.cd0);  // the other player keeps SPEC §1

  const std::string ptr = "/game/pursuer/aircraft/";
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "cd0", -0.01)), ptr + "cd0", "within [0, 1]"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "k2", 11)), ptr + "k2", "within [0, 10]"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "thrust_c_lb_per_ft_s", "18")),
                           ptr + "thrust_c_lb_per_ft_s", "finite number"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "max_mach", 0)), ptr + "max_mach", "(0, 2]"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "lift_slope_per_ft_s", 0)),
                           ptr + "lift_slope_per_ft_s", "(0, 1]"));
  // 0.01422 − 0.001·20 < 0: no speed sustains a level turn at 20,000 ft.
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "lift_slope_altitude_per_kft", 0.001)),
                           ptr + "lift_slope_altitude_per_kft", "positive lift slope at the altitude"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "drag", 1)), ptr + "drag", "unknown field"));
  // A Mach limit that excludes the end speed: 850 ft/s > 0.8 · 1036.94 ft/s.
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), ptr + "max_mach", 0.8)), "/game/pursuer/speed_ft_s",
                           "end speed V(t_f)"));
}

TEST(VvRequest, TheConstantVelocityModelRejectsTheVvAircraftFields) {
  const std::string ptr = "/game/pursuer/aircraft/cd0";
  EXPECT_TRUE(HasViolation(Violations(With(Cv("endpoints"), ptr, 0.02)), ptr,
                           "unknown field (only the variable_velocity model uses"));
}

TEST(VvRequest, ATurnLimitOverrideKeepsTheAircraftForThrustAndDrag) {
  json doc = Vv("endpoints");
  doc["game"]["pursuer"]["load_factor_max"] = 4;
  doc["game"]["pursuer"]["aircraft"] = {{"cd0", 0.03}};
  const Parsed r = ParseOk(doc);
  EXPECT_EQ(r.game.pursuer.turn_limit.kind, TurnLimit::Kind::kLoadFactor);
  EXPECT_EQ(r.game.pursuer.aircraft.cd0, 0.03);
  // With an override the end speed must still lie in the aircraft's domain (the VV game
  // integrates the speed law of that aircraft); CV only caps it at 5000 ft/s.
  doc["game"]["pursuer"]["speed_ft_s"] = 1200;
  EXPECT_TRUE(HasViolation(Violations(doc), "/game/pursuer/speed_ft_s", "speed domain"));
}

TEST(VvRequest, DispersalSearchHasTheVvDefaultsAndAcceptsPositiveNu) {
  const Parsed r = ParseOk(Vv("dispersal"));
  const VvDispersalOptions d;
  EXPECT_EQ(r.search.nu_min, d.nu_min);
  EXPECT_EQ(r.search.nu_max, d.nu_max);  // 0.4 > 0: the ν search crosses ν = 0
  EXPECT_EQ(r.search.nu_samples, d.nu_samples);
  EXPECT_EQ(r.search.search_horizon_s, d.search_horizon_s);
  EXPECT_EQ(ParseOk(Cv("dispersal")).search.nu_max, DispersalOptions{}.nu_max);  // CV unchanged
  EXPECT_TRUE(HasViolation(Violations(With(Vv("dispersal"), "/search", json{{"nu_min", 0.0}, {"nu_max", 0.4}})),
                           "/search/nu_min", "the singular-arc method"));
  EXPECT_TRUE(HasViolation(Violations(With(Cv("dispersal"), "/search", json{{"nu_min", -1}, {"nu_max", 0.4}})),
                           "/search/nu_max", "within [-1000, 0)"));
}

TEST(VvRequest, PartitionEndSpeedsDefaultToTheGamesPairAndAreValidated) {
  const Parsed r = ParseOk(Vv("partition"));
  ASSERT_EQ(r.band.end_speeds.size(), 1u);
  EXPECT_EQ(r.band.end_speeds[0].pursuer_ft_s, 850.0);
  EXPECT_EQ(r.band.end_speeds[0].evader_ft_s, 780.0);
  const json two = json::array({{{"pursuer_ft_s", 850}, {"evader_ft_s", 780}}, {{"pursuer_ft_s", 800}, {"evader_ft_s", 820}}});
  const Parsed swept = ParseOk(With(Vv("partition"), "/band/end_speeds", two));
  ASSERT_EQ(swept.band.end_speeds.size(), 2u);
  EXPECT_EQ(swept.band.end_speeds[1].evader_ft_s, 820.0);

  // Each speed against its aircraft's domain at the altitude (Mach 0.9 = 933.2 ft/s at 20,000 ft).
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/end_speeds",
                                           json::array({{{"pursuer_ft_s", 1000}, {"evader_ft_s", 780}}}))),
                           "/band/end_speeds/0/pursuer_ft_s", "speed domain"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/end_speeds",
                                           json::array({{{"pursuer_ft_s", 850}, {"evader_ft_s", 300}}}))),
                           "/band/end_speeds/0/evader_ft_s", "speed domain"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/end_speeds", json::array({{{"pursuer_ft_s", 850}}}))),
                           "/band/end_speeds/0/evader_ft_s", "is required"));
  EXPECT_TRUE(HasViolation(
      Violations(With(Vv("partition"), "/band/end_speeds",
                      json::array({{{"pursuer_ft_s", 850}, {"evader_ft_s", 780}, {"speed", 1}}}))),
      "/band/end_speeds/0/speed", "unknown field"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/end_speeds", json::array({850}))),
                           "/band/end_speeds/0", "must be an object"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/end_speeds", json::array())), "/band/end_speeds",
                           "must be an array of 1 to 100"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/end_speeds", 850)), "/band/end_speeds",
                           "must be an array of 1 to 100"));
  // The band's work: ν values × end-speed pairs.
  json big = With(Vv("partition"), "/band/end_speeds", two);
  big["band"]["nu"] = {{"min", -3}, {"max", 0.4}, {"count", 1001}};
  EXPECT_TRUE(HasViolation(Violations(big), "/band/end_speeds", "band.nu values x end_speeds pairs must be <= 2000"));
  // The singular-arc family is CV only; the end-speed sweep is VV only.
  EXPECT_TRUE(HasViolation(Violations(With(Vv("partition"), "/band/singular_family_samples", 10)),
                           "/band/singular_family_samples", "no singular-arc family"));
  EXPECT_TRUE(HasViolation(Violations(With(Cv("partition"), "/band/end_speeds", two)), "/band/end_speeds",
                           "only the variable_velocity model sweeps end speeds"));
}

// ---- canonical form -------------------------------------------------------------------------

TEST(VvCanonical, ReparsesToTheSameRequestAndFillsTheFullAircraft) {
  for (const char* kind : {"endpoints", "trajectories", "dispersal", "partition"}) {
    json doc = Vv(kind);
    doc["game"]["evader"]["turn_rate_rad_s"] = 0.2;
    doc["game"]["evader"]["aircraft"] = {{"k1", 0.09}};
    const json canonical = Canonicalize(ParseOk(doc));
    EXPECT_EQ(canonical["game"]["model"], "variable_velocity");
    EXPECT_EQ(canonical["game"]["pursuer"]["aircraft"].size(), 14u) << kind;
    EXPECT_EQ(canonical["game"]["evader"]["aircraft"]["k1"], 0.09);
    EXPECT_EQ(canonical["game"]["evader"]["turn_rate_rad_s"], 0.2);
    EXPECT_EQ(Canonicalize(ParseOk(canonical)), canonical) << kind;
    // Omitted defaults and explicit defaults have one canonical form (one cache key).
    EXPECT_EQ(Canonicalize(ParseOk(Vv(kind))), Canonicalize(ParseOk(Canonicalize(ParseOk(Vv(kind)))))) << kind;
  }
  // A partition's band: the end speeds filled in (the game's pair), no singular family.
  const json band = Canonicalize(ParseOk(Vv("partition")))["band"];
  EXPECT_EQ(band["end_speeds"], json::array({{{"pursuer_ft_s", 850.0}, {"evader_ft_s", 780.0}}}));
  EXPECT_FALSE(band.contains("singular_family_samples"));
  EXPECT_EQ(Canonicalize(ParseOk(With(Vv("partition"), "/band/end_speeds",
                                      json::array({{{"pursuer_ft_s", 850}, {"evader_ft_s", 780}}})))),
            Canonicalize(ParseOk(Vv("partition"))));
  json swept = With(Vv("partition"), "/band/end_speeds", json::array({{{"pursuer_ft_s", 800}, {"evader_ft_s", 780}}}));
  const json swept_canonical = Canonicalize(ParseOk(swept));
  EXPECT_EQ(Canonicalize(ParseOk(swept_canonical)), swept_canonical);
  EXPECT_NE(swept_canonical, Canonicalize(ParseOk(Vv("partition"))));
  EXPECT_FALSE(Canonicalize(ParseOk(Cv("partition")))["band"].contains("end_speeds"));
  // The CV canonical player is the v1 three-field aircraft, and the model differs.
  const json cv = Canonicalize(ParseOk(Cv("endpoints")));
  EXPECT_EQ(cv["game"]["pursuer"]["aircraft"].size(), 3u);
  EXPECT_NE(cv.dump(), Canonicalize(ParseOk(Vv("endpoints"))).dump());
}

// ---- RunAnalysis --------------------------------------------------------------------------

TEST(VvRunAnalysis, EndpointsAreTheCvEndPointsAtTheEndSpeeds) {
  json vv = Vv("endpoints"), cv = Cv("endpoints");
  vv["nu"] = cv["nu"] = {-0.3, -0.05, 0.2};
  const json v = RunAnalysis(ParseOk(vv), {});
  const json c = RunAnalysis(ParseOk(cv), {});
  EXPECT_EQ(v["model"], "variable_velocity");
  EXPECT_FALSE(c.contains("model"));
  EXPECT_EQ(v["status"], "ok");
  ASSERT_FALSE(v["end_points"].empty());
  EXPECT_EQ(v["end_points"], c["end_points"]);  // the same function on the same game
  const json& p = v["game"]["pursuer"];
  EXPECT_EQ(p["speed_tf_ft_s"], 850.0);
  EXPECT_EQ(p["u_max_tf"], c["game"]["pursuer"]["u_max"]);
  EXPECT_TRUE(p["speed_dynamics"].get<bool>());
  EXPECT_GT(p["drag_a5_lb_ft6_per_s6"].get<double>(), 0.0);
  EXPECT_CLOSE(p["corner_speed_ft_s"].get<double>(), 844.6, 0.05);  // docs: V_c = 844.6 ft/s (0.1 ft/s quoted)
}

TEST(VvRunAnalysis, TrajectoriesCarryTheSpeedHistoriesAndStopAtTheSpeedLimit) {
  json doc = Vv("trajectories");
  doc["nu"] = {0.1};
  doc["integration"] = {{"horizon_s", 30}, {"sample_spacing_s", 0.5}};
  const json r = RunAnalysis(ParseOk(doc), {});
  ASSERT_FALSE(r["trajectories"].empty());
  const double a = 1036.94;  // speed of sound at 20,000 ft (ft/s), the table row of aircraft.cc
  bool speed_stop = false;
  for (const json& t : r["trajectories"]) {
    ASSERT_GT(t["samples"].size(), 2u);
    const json& first = t["samples"].front();
    const json& last = t["samples"].back();
    EXPECT_EQ(first["x"].size(), 6u);
    EXPECT_EQ(first["lambda"].size(), 6u);
    EXPECT_EQ(first["x"][4], 850.0);
    EXPECT_EQ(first["x"][5], 780.0);
    EXPECT_EQ(first["lambda"][4], 0.0);  // λ5(t_f) = λ6(t_f) = 0 (SPEC §5)
    EXPECT_NE(last["x"][4].get<double>(), 850.0);  // the speeds change (V̇ ≠ 0)
    EXPECT_CLOSE(last["pursuer_mach"].get<double>(), last["x"][4].get<double>() / a, kMachTolerance);
    EXPECT_LE(t["max_abs_hamiltonian"].get<double>(), kHamiltonianTolerance);
    EXPECT_TRUE(first.contains("pursuer_arc"));
    // docs/VARIABLE_VELOCITY.md §4: for ν ≥ 0.05 every trajectory reaches Mach 0.9 in 4–7 s.
    if (t["termination"] == "speed_out_of_range") {
      speed_stop = true;
      EXPECT_EQ(t["status"], "out_of_domain");
      EXPECT_LT(last["t_s"].get<double>(), -4.0);
      EXPECT_GT(last["t_s"].get<double>(), -7.0);
      EXPECT_NEAR(std::max(last["pursuer_mach"].get<double>(), last["evader_mach"].get<double>()), 0.9,
                  1e-9);  // located root of the speed-validity event (CVODE root tolerance ~1e-12 s)
    }
  }
  EXPECT_TRUE(speed_stop);
  EXPECT_EQ(r["status"], "out_of_domain");
}

TEST(VvRunAnalysis, TrajectoriesWithoutSpeedDynamicsReduceToTheCvDocument) {
  json vv = Reduced("trajectories"), cv = Cv("trajectories");
  vv["nu"] = cv["nu"] = {-0.3, -0.05, 0.2};
  const json v = RunAnalysis(ParseOk(vv), {});
  const json c = RunAnalysis(ParseOk(cv), {});
  EXPECT_EQ(v["status"], c["status"]);
  ASSERT_EQ(v["trajectories"].size(), c["trajectories"].size());
  ASSERT_GE(v["trajectories"].size(), 3u);
  for (std::size_t i = 0; i < v["trajectories"].size(); ++i) {
    const json& vt = v["trajectories"][i];
    const json& ct = c["trajectories"][i];
    EXPECT_EQ(vt["termination"], ct["termination"]);
    EXPECT_EQ(vt["end_point"], ct["end_point"]);
    ASSERT_EQ(vt["samples"].size(), ct["samples"].size());
    for (std::size_t k = 0; k < vt["samples"].size(); ++k) {
      const json& vs = vt["samples"][k];
      const json& cs = ct["samples"][k];
      EXPECT_EQ(vs["t_s"], cs["t_s"]);
      EXPECT_CLOSE(vs["p_ft"].get<double>(), cs["p_ft"].get<double>(), kReductionPositionToleranceFt);
      EXPECT_CLOSE(vs["q_ft"].get<double>(), cs["q_ft"].get<double>(), kReductionPositionToleranceFt);
      EXPECT_CLOSE(vs["relative_heading_rad"].get<double>(), cs["relative_heading_rad"].get<double>(),
                   kReductionHeadingToleranceRad);
      for (int j = 2; j < 4; ++j) {
        EXPECT_CLOSE(vs["lambda"][j].get<double>(), cs["lambda"][j].get<double>(), kReductionCostateTolerance);
      }
      EXPECT_EQ(vs["x"][4], 850.0);  // V̇ ≡ 0 exactly
      EXPECT_EQ(vs["x"][5], 780.0);
    }
  }
}

TEST(VvRunAnalysis, DispersalWithoutSpeedDynamicsReducesToTheCvDocument) {
  json vv = Reduced("dispersal");
  // The CV defaults, so both searches run on the same grids (VV defaults: ν up to 0.4).
  const DispersalOptions d;
  vv["search"] = {{"nu_min", d.nu_min}, {"nu_max", d.nu_max}, {"nu_samples", d.nu_samples},
                  {"max_dwell_s", d.max_dwell_s}, {"dwell_samples", d.dwell_samples}, {"horizon_s", d.search_horizon_s}};
  const json v = RunAnalysis(ParseOk(vv), {});
  const json c = RunAnalysis(ParseOk(Cv("dispersal")), {});
  ASSERT_EQ(v["status"], "ok") << v["message"];
  ASSERT_EQ(c["status"], "ok");
  EXPECT_EQ(v["method"], "singular_arc");
  EXPECT_EQ(v["nu_star"], c["nu_star"]);  // the same ch. V search on the same game
  EXPECT_EQ(v["dwell_s"], c["dwell_s"]);
  EXPECT_EQ(v["end_point"], c["end_point"]);
  EXPECT_CLOSE(v["x_ds"]["p_ft"].get<double>(), c["x_ds"]["p_ft"].get<double>(), kReductionXdsToleranceFt);
  EXPECT_CLOSE(v["x_ds"]["t0_s"].get<double>(), c["x_ds"]["t0_s"].get<double>(), kReductionXdsTimeToleranceS);
  for (int j = 0; j < 4; ++j) {
    EXPECT_CLOSE(v["lambda_t0"][j].get<double>(), c["lambda_t0"][j].get<double>(), kReductionXdsCostateTolerance);
    EXPECT_CLOSE(v["lambda_t0_mirror"][j].get<double>(), c["lambda_t0_mirror"][j].get<double>(),
                 kReductionXdsCostateTolerance);
  }
  EXPECT_EQ(v["x_ds"]["state"][4], 850.0);
  EXPECT_EQ(v["x_ds"]["root"], "chapter_v_singular_arc");  // the thesis's construction, exact
  ASSERT_EQ(v["trajectories"].size(), 2u);
  EXPECT_EQ(v["trajectories"][1]["end_point"], c["trajectories"][1]["end_point"]);
}

TEST(VvRunAnalysis, ChapterSixDispersalByTheNuSearch) {
  json doc = Vv("dispersal");
  // A narrow grid around the one root of docs/VARIABLE_VELOCITY.md (ν = −0.0964745).
  doc["search"] = {{"nu_min", -0.12}, {"nu_max", -0.08}, {"nu_samples", 5}};
  doc["integration"] = {{"sample_spacing_s", 1.0}};
  const json r = RunAnalysis(ParseOk(doc), {});
  ASSERT_EQ(r["status"], "ok") << r["message"];
  EXPECT_EQ(r["method"], "nu_search");
  EXPECT_CLOSE(r["x_ds"]["p_ft"].get<double>(), 11898.6, kChapterSixXdsToleranceFt);
  // The document says which root it is: not the ch. V point moved by thrust and drag (§5c).
  EXPECT_EQ(r["x_ds"]["root"], "rearmost_nu_root");
  EXPECT_CLOSE(r["x_ds"]["state"][4].get<double>(), 592.86, kChapterSixSpeedToleranceFtS);
  EXPECT_CLOSE(r["x_ds"]["state"][5].get<double>(), 598.67, kChapterSixSpeedToleranceFtS);
  EXPECT_EQ(r["lambda_t0"].size(), 6u);
  EXPECT_LT(r["lambda_t0"][4].get<double>(), 0.0);  // a faster P lowers φ
  EXPECT_GT(r["lambda_t0"][5].get<double>(), 0.0);
  EXPECT_EQ(r["lambda_t0_ebody"]["lambda_pursuer_speed"], r["lambda_t0"][4]);
  EXPECT_EQ(r["lambda_t0_mirror"][4], r["lambda_t0"][4]);  // the mirror keeps λ5, λ6
  ASSERT_EQ(r["trajectories"].size(), 2u);
  for (const json& t : r["trajectories"]) {
    EXPECT_EQ(t["termination"], "q_crossing");
    EXPECT_LE(t["max_abs_hamiltonian"].get<double>(), kHamiltonianTolerance);
  }
  ASSERT_FALSE(r["candidates"].empty());
}

// The chapter VI partition: x_DS lies ahead of x_PB, so the document reports the crossings
// over their own p range and claims no interval (no rear_p_ft, no projection).
TEST(VvRunAnalysis, ChapterSixPartitionReportsTheCrossingsWithoutAnInterval) {
  json doc = Vv("partition");
  doc["search"] = {{"nu_min", -0.12}, {"nu_max", -0.08}, {"nu_samples", 5}};  // as the dispersal test
  doc["integration"] = {{"sample_spacing_s", 1.0}};
  doc["band"] = {{"nu", {{"min", -0.5}, {"max", 0.4}, {"count", 19}}}, {"bins", 10}};
  const json r = RunAnalysis(ParseOk(doc), {});
  ASSERT_EQ(r["status"], "ok") << r["message"];
  EXPECT_EQ(r["model"], "variable_velocity");
  EXPECT_EQ(r["method"], "nu_family");
  EXPECT_FALSE(r.contains("bup_circle"));
  EXPECT_FALSE(r.contains("pq_projection"));
  EXPECT_EQ(r["dispersal"]["method"], "nu_search");
  EXPECT_CLOSE(r["dispersal"]["x_ds"]["p_ft"].get<double>(), 11898.6, kChapterSixXdsToleranceFt);
  const json& axis = r["p_axis"];
  EXPECT_FALSE(axis["interval_bounded_by_x_ds"].get<bool>());
  EXPECT_FALSE(axis.contains("rear_p_ft"));
  EXPECT_FALSE(axis.contains("crossings_outside_interval"));
  EXPECT_EQ(axis["x_ds_p_ft"], r["dispersal"]["x_ds"]["p_ft"]);
  EXPECT_EQ(axis["front_p_ft"], 2000.0);
  EXPECT_NE(r["message"].get<std::string>().find("ahead of x_PB"), std::string::npos);
  const json& crossings = axis["crossings"];
  ASSERT_FALSE(crossings.empty());
  double lo = crossings[0]["p_ft"].get<double>(), hi = lo;
  int computed = 0;
  for (const json& c : crossings) {
    lo = std::min(lo, c["p_ft"].get<double>());
    hi = std::max(hi, c["p_ft"].get<double>());
    EXPECT_FALSE(c["within_interval"].get<bool>());
    EXPECT_GT(c["pursuer_speed_ft_s"].get<double>(), 353.0);
    EXPECT_LE(c["pursuer_speed_ft_s"].get<double>(), 933.3);
    EXPECT_EQ(c["pursuer_speed_tf_ft_s"], 850.0);
    EXPECT_EQ(c["evader_speed_tf_ft_s"], 780.0);
    EXPECT_LE(c["max_abs_hamiltonian"].get<double>(), 5e-8);  // core's vv_partition_test bound
    if (!c["mirrored"].get<bool>()) ++computed;
  }
  EXPECT_EQ(axis["band_p_min_ft"].get<double>(), lo);
  EXPECT_EQ(axis["band_p_max_ft"].get<double>(), hi);
  EXPECT_EQ(axis["crossings_behind_x_ds"].get<int>() + axis["crossings_ahead_of_x_ds"].get<int>(), computed);
  EXPECT_EQ(computed + axis["trajectories_out_of_domain"].get<int>() + axis["trajectories_without_crossing"].get<int>() +
                axis["trajectories_failed"].get<int>(),
            r["trajectories_integrated"].get<int>());
  for (const json& b : axis["heading_band"]) {
    EXPECT_LE(b["pursuer_speed_min_ft_s"].get<double>(), b["pursuer_speed_max_ft_s"].get<double>());
    EXPECT_LE(b["evader_speed_min_ft_s"].get<double>(), b["evader_speed_max_ft_s"].get<double>());
    EXPECT_EQ(b["heading_min_rad"].get<double>(), -b["heading_max_rad"].get<double>());  // the mirrors
  }
}

// With V̇ ≡ 0 the x_DS lies behind x_PB: the document then has the ch. V interval and
// projection, and its ν-family crossings are the CV document's.
TEST(VvRunAnalysis, PartitionWithoutSpeedDynamicsReducesToTheCvDocument) {
  json vv = Reduced("partition");
  const DispersalOptions d;
  vv["search"] = {{"nu_min", d.nu_min}, {"nu_max", d.nu_max}, {"nu_samples", d.nu_samples},
                  {"max_dwell_s", d.max_dwell_s}, {"dwell_samples", d.dwell_samples}, {"horizon_s", d.search_horizon_s}};
  json cv = With(Cv("partition"), "/band/singular_family_samples", 0);
  const json v = RunAnalysis(ParseOk(vv), {});
  const json c = RunAnalysis(ParseOk(cv), {});
  ASSERT_EQ(v["status"], "ok") << v["message"];
  ASSERT_EQ(c["status"], "ok") << c["message"];
  EXPECT_EQ(v["dispersal"]["method"], "singular_arc");
  EXPECT_TRUE(v["p_axis"]["interval_bounded_by_x_ds"].get<bool>());
  EXPECT_CLOSE(v["p_axis"]["rear_p_ft"].get<double>(), c["p_axis"]["rear_p_ft"].get<double>(), kReductionXdsToleranceFt);
  EXPECT_EQ(v["p_axis"]["front_p_ft"], c["p_axis"]["front_p_ft"]);
  EXPECT_EQ(v["pq_projection"].size(), c["pq_projection"].size());
  int matched = 0;
  for (const json& cc : c["p_axis"]["crossings"]) {
    if (cc["t_s"].get<double>() >= -VvDispersalOptions{}.min_crossing_time_s) continue;  // VV takes a later one
    for (const json& vc : v["p_axis"]["crossings"]) {
      if (vc["nu"] != cc["nu"] || vc["branch"] != cc["branch"] || vc["mirrored"] != cc["mirrored"]) continue;
      EXPECT_CLOSE(vc["p_ft"].get<double>(), cc["p_ft"].get<double>(), kReductionPositionToleranceFt);
      EXPECT_CLOSE(vc["relative_heading_rad"].get<double>(), cc["relative_heading_rad"].get<double>(),
                   kReductionHeadingToleranceRad);
      EXPECT_EQ(vc["within_interval"], cc["within_interval"]);
      EXPECT_EQ(vc["pursuer_speed_ft_s"], 850.0);
      ++matched;
    }
  }
  EXPECT_GT(matched, 100);
}

// A VV partition takes its dispersal from the VV member of the intermediates (a CV
// dispersal result is another type and never stands in for it) and gives the same document.
TEST(VvRunAnalysis, PartitionReusesTheVvDispersalIntermediate) {
  json part = Vv("partition");
  part["search"] = {{"nu_min", -0.12}, {"nu_max", -0.08}, {"nu_samples", 5}};
  part["band"] = {{"nu", {-0.3, 0.1, 0.3}}};
  const Parsed partition = ParseOk(part);
  AnalysisIntermediates from_dispersal;
  RunAnalysisWith(DependencyOf(partition, IntermediateSlot::kDispersal), {}, {}, &from_dispersal);
  ASSERT_TRUE(Held<VvDispersalResult>(from_dispersal.dispersal));
  EXPECT_FALSE(Held<DispersalResult>(from_dispersal.dispersal));
  AnalysisIntermediates fresh_produced, reused_produced;
  const json fresh = RunAnalysisWith(partition, {}, {}, &fresh_produced);
  const json reused = RunAnalysisWith(partition, {}, from_dispersal, &reused_produced);
  ASSERT_EQ(fresh["status"], "ok") << fresh["message"];
  EXPECT_EQ(reused, fresh);
  EXPECT_TRUE(Held<VvDispersalResult>(fresh_produced.dispersal));
  EXPECT_TRUE(fresh_produced.end_points);
  EXPECT_FALSE(Held<DispersalResult>(fresh_produced.dispersal));
  EXPECT_EQ(Held<VvDispersalResult>(reused_produced.dispersal), Held<VvDispersalResult>(from_dispersal.dispersal));
}

}  // namespace
}  // namespace pkbarrier::api
