// game.model "variable_velocity" (thesis ch. VI; docs/VARIABLE_VELOCITY.md): validation
// of the aircraft fields and the kinds, the canonical form, and RunAnalysis of the three
// VV kinds, including the reduction (thrust and drag zero: V̇ ≡ 0) to the CV documents.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/vv_game.h"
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

TEST(VvRequest, EndpointsTrajectoriesAndDispersalAcceptTheModel) {
  for (const char* kind : {"endpoints", "trajectories", "dispersal"}) {
    const AnalysisRequest r = ParseOk(Vv(kind));
    EXPECT_TRUE(r.game.IsVariableVelocity()) << kind;
  }
}

// The level-set kinds accept the model: tests/api/capture_kinds_test.cc (VariableVelocity*).
TEST(VvRequest, PartitionRejectsTheModelAtGameModel) {
  EXPECT_TRUE(HasViolation(Violations(Vv("partition")), "/game/model", "no singular arc"));
  EXPECT_TRUE(HasViolation(Violations(With(Vv("endpoints"), "/game/model", "supersonic")), "/game/model",
                           "must be \"constant_velocity\" or \"variable_velocity\""));
}

TEST(VvRequest, TheChapterSixDefaultsResolveToChapterSixGame) {
  const VvGame g = ResolveVvGame(ParseOk(Vv("endpoints")).game);
  const VvGame expected = ChapterSixGame();
  EXPECT_EQ(g.pursuer_speed_tf_ft_s, expected.pursuer_speed_tf_ft_s);
  EXPECT_EQ(g.evader_speed_tf_ft_s, expected.evader_speed_tf_ft_s);
  EXPECT_EQ(g.target.semi_minor_ft, expected.target.semi_minor_ft);
  for (const VvPlayer* p : {&g.pursuer, &g.evader}) {
    EXPECT_EQ(p->aircraft().A3(), expected.pursuer.aircraft().A3());
    EXPECT_EQ(p->aircraft().A4(), expected.pursuer.aircraft().A4());
    EXPECT_EQ(p->aircraft().A5(), expected.pursuer.aircraft().A5());
    EXPECT_EQ(p->Thrust(850.0), expected.pursuer.Thrust(850.0));
  }
  // ResolveGame of a VV request is the CV game at the end speeds (the VV end points).
  const CvGame cv = ResolveGame(ParseOk(Vv("endpoints")).game);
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
  const AnalysisRequest r = ParseOk(With(Vv("endpoints"), "/game/evader/aircraft", a));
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
  const AnalysisRequest r = ParseOk(doc);
  EXPECT_EQ(r.game.pursuer.turn_limit.kind, TurnLimit::Kind::kLoadFactor);
  EXPECT_EQ(r.game.pursuer.aircraft.cd0, 0.03);
  // With an override the end speed must still lie in the aircraft's domain (the VV game
  // integrates the speed law of that aircraft); CV only caps it at 5000 ft/s.
  doc["game"]["pursuer"]["speed_ft_s"] = 1200;
  EXPECT_TRUE(HasViolation(Violations(doc), "/game/pursuer/speed_ft_s", "speed domain"));
}

TEST(VvRequest, DispersalSearchHasTheVvDefaultsAndAcceptsPositiveNu) {
  const AnalysisRequest r = ParseOk(Vv("dispersal"));
  const VvDispersalOptions d;
  EXPECT_EQ(r.search.nu_min, d.nu_min);
  EXPECT_EQ(r.search.nu_max, d.nu_max);  // 0.4 > 0: the ν search crosses ν = 0
  EXPECT_EQ(r.search.nu_samples, d.nu_samples);
  EXPECT_EQ(r.search.horizon_s, d.search_horizon_s);
  EXPECT_EQ(ParseOk(Cv("dispersal")).search.nu_max, DispersalOptions{}.nu_max);  // CV unchanged
  EXPECT_TRUE(HasViolation(Violations(With(Vv("dispersal"), "/search", json{{"nu_min", 0.0}, {"nu_max", 0.4}})),
                           "/search/nu_min", "the singular-arc method"));
  EXPECT_TRUE(HasViolation(Violations(With(Cv("dispersal"), "/search", json{{"nu_min", -1}, {"nu_max", 0.4}})),
                           "/search/nu_max", "within [-1000, 0)"));
}

// ---- canonical form -------------------------------------------------------------------------

TEST(VvCanonical, ReparsesToTheSameRequestAndFillsTheFullAircraft) {
  for (const char* kind : {"endpoints", "trajectories", "dispersal"}) {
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

}  // namespace
}  // namespace pkbarrier::api
