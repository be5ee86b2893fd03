// ParseAnalysisRequest / Canonicalize / ResolveGame: the v1 request contract.
#include "pkbarrier/api/request.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "pkbarrier/game.h"
#include "api_test_util.h"
#include "test_util.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

// Agreement of two ways of computing the same double (a sqrt and a product).
constexpr double kRoundingTolerance = 1e-9;

json Minimal(const std::string& kind) {
  return {{"kind", kind},
          {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}}}};
}

const Violation* Find(const std::vector<Violation>& vs, const std::string& field) {
  for (const Violation& v : vs) {
    if (v.field == field) return &v;
  }
  return nullptr;
}

// ---- accepted requests ------------------------------------------------------------------

TEST(ParseAnalysisRequest, MinimalRequestOfEachKind) {
  EXPECT_EQ(ParseOk(Minimal("endpoints")).kind, AnalysisKind::kEndpoints);
  EXPECT_EQ(ParseOk(Minimal("trajectories")).kind, AnalysisKind::kTrajectories);
  EXPECT_EQ(ParseOk(Minimal("dispersal")).kind, AnalysisKind::kDispersal);
  EXPECT_EQ(ParseOk(Minimal("partition")).kind, AnalysisKind::kPartition);
}

TEST(ParseAnalysisRequest, TheChapterFiveRequestResolvesToTheChapterFiveGame) {
  const Parsed r = ParseOk(json::parse(
      R"({"kind":"dispersal","game":{"model":"constant_velocity","altitude_ft":20000,
          "pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},"target":{"pk":0.5555555555555556}}})"));
  const CvGame game = ResolveGame(r);
  const CvGame expected = ChapterFiveGame();
  EXPECT_EQ(game.pursuer_speed_ft_s, expected.pursuer_speed_ft_s);
  EXPECT_EQ(game.evader_speed_ft_s, expected.evader_speed_ft_s);
  EXPECT_EQ(game.pursuer_u_max, expected.pursuer_u_max);
  EXPECT_EQ(game.evader_u_max, expected.evader_u_max);
  EXPECT_CLOSE(game.target.semi_minor_ft, expected.target.semi_minor_ft, kRoundingTolerance);
}

TEST(ParseAnalysisRequest, PkAndContourAreEquivalent) {
  const CvGame by_pk = ResolveGame(ParseOk(With(Minimal("endpoints"), "/game/target", {{"pk", 5.0 / 9.0}})));
  const CvGame by_contour =
      ResolveGame(ParseOk(With(Minimal("endpoints"), "/game/target", {{"contour_semi_minor_ft", 2000}})));
  EXPECT_CLOSE(by_pk.target.semi_minor_ft, 2000.0, kRoundingTolerance);
  EXPECT_CLOSE(by_contour.target.Pk(), 5.0 / 9.0, kRoundingTolerance);
  // The default target is the 2000 ft contour.
  EXPECT_EQ(ResolveGame(ParseOk(Minimal("endpoints"))).target.semi_minor_ft, 2000.0);
}

TEST(ParseAnalysisRequest, TurnLimitOverrides) {
  const CvGame lf = ResolveGame(ParseOk(With(Minimal("dispersal"), "/game/evader/load_factor_max", 2.5)));
  EXPECT_CLOSE(lf.evader_u_max, std::sqrt(2.5 * 2.5 - 1.0), kRoundingTolerance);
  const CvGame tr = ResolveGame(ParseOk(With(Minimal("dispersal"), "/game/pursuer/turn_rate_rad_s", 0.2)));
  EXPECT_CLOSE(tr.PursuerMaxTurnRate(), 0.2, kRoundingTolerance);
  const CvGame heavy =
      ResolveGame(ParseOk(With(Minimal("dispersal"), "/game/pursuer/aircraft", {{"pilot_load_limit", 3}})));
  EXPECT_CLOSE(heavy.pursuer_u_max, std::sqrt(8.0), kRoundingTolerance);
}

TEST(Canonicalize, FillsEveryDefault) {
  const json c = Canonicalize(ParseOk(Minimal("endpoints")));
  EXPECT_EQ(c["kind"], "endpoints");
  EXPECT_EQ(c["game"]["model"], "constant_velocity");
  EXPECT_EQ(c["game"]["altitude_ft"], 20000.0);
  EXPECT_EQ(c["game"]["pursuer"], json({{"speed_ft_s", 850.0},
                                        {"aircraft", {{"weight_lb", 41500.0},
                                                      {"wing_area_ft2", 530.0},
                                                      {"pilot_load_limit", 5.0}}}}));
  EXPECT_EQ(c["game"]["target"], json({{"contour_semi_minor_ft", 2000.0},
                                       {"contour_model", {{"offset_ft", 5000.0},
                                                          {"eccentricity", 2.0},
                                                          {"zero_contour_semi_minor_ft", 3000.0}}}}));
  EXPECT_EQ(c["nu"], json({{"min", -3.0}, {"max", 0.4}, {"count", 69}}));
  EXPECT_EQ(c["forward_check_s"], EndPointOptions{}.forward_check_s);
  EXPECT_FALSE(c.contains("integration"));  // endpoints integrate nothing
  EXPECT_FALSE(c.contains("loci"));

  const json d = Canonicalize(ParseOk(Minimal("dispersal")));
  EXPECT_EQ(d["integration"], json({{"rtol", 1e-10}, {"sample_spacing_s", 0.1}, {"max_steps", 200000}}));
  EXPECT_EQ(d["search"], json({{"nu_min", -3.0}, {"nu_max", -1e-3}, {"nu_samples", 60},
                               {"max_dwell_s", 30.0}, {"dwell_samples", 61}, {"horizon_s", 40.0}}));
  const json p = Canonicalize(ParseOk(Minimal("partition")));
  EXPECT_EQ(p["band"], json({{"nu", {{"min", -3.0}, {"max", 0.4}, {"count", 69}}},
                             {"singular_family_samples", 41}, {"bins", 40}, {"horizon_s", 60.0}}));
  const json t = Canonicalize(ParseOk(Minimal("trajectories")));
  EXPECT_EQ(t["nu"], json({-0.05}));
  EXPECT_EQ(t["stop"], json({{"q_crossing", 0}}));
  EXPECT_EQ(t["integration"]["horizon_s"], 60.0);
}

// −0.0 and 0 are one request: one canonical form, one hash (issue 12), and the request the
// numerics get holds +0 (a signed zero could otherwise print as -0.0 in a result).
TEST(Canonicalize, NegativeZeroIsZero) {
  const std::vector<std::string> bodies = {
      R"({"kind": "trajectories", "game": {"pursuer": {"speed_ft_s": 850}, "evader": {"speed_ft_s": 780}},
          "nu": [ZERO, 0.1], "stop": {"box": {"p_min_ft": -1000, "p_max_ft": ZERO, "q_min_ft": ZERO, "q_max_ft": 5}}})",
      R"({"kind": "simulate", "game": {"pursuer": {"speed_ft_s": 850}, "evader": {"speed_ft_s": 780}},
          "strategies": {"pursuer": "hard_left", "evader": "straight"},
          "start": {"x_ft": -5000, "y_ft": ZERO, "psi_rad": ZERO}})",
      R"({"kind": "capture_region", "game": {"pursuer": {"speed_ft_s": 850}, "evader": {"speed_ft_s": 780}},
          "grid": {"x_ft": {"min": -9000, "max": -1000, "nodes": 9}, "y_ft": {"min": -6000, "max": 6000, "nodes": 9},
                   "psi_nodes": 8},
          "probe": [[-5000, ZERO, ZERO]], "slices": {"psi_deg": [ZERO, 10]}})",
      R"({"kind": "endpoints", "game": {"pursuer": {"speed_ft_s": 850}, "evader": {"speed_ft_s": 780}},
          "nu": {"min": -1, "max": ZERO, "count": 3}})"};
  auto with = [](std::string body, const std::string& zero) {
    for (std::size_t at = body.find("ZERO"); at != std::string::npos; at = body.find("ZERO")) body.replace(at, 4, zero);
    return body;
  };
  for (const std::string& body : bodies) {
    auto plus = ParseAnalysisRequest(with(body, "0"), Limits{});
    auto minus = ParseAnalysisRequest(with(body, "-0.0"), Limits{});
    ASSERT_TRUE(plus.has_value()) << FormatViolation(plus.error().front());
    ASSERT_TRUE(minus.has_value()) << FormatViolation(minus.error().front());
    EXPECT_EQ(minus.value()->hash(), plus.value()->hash()) << body;
    const std::string text = minus.value()->canonical().dump();
    EXPECT_EQ(text, plus.value()->canonical().dump());
    EXPECT_EQ(text.find("-0.0"), std::string::npos) << text;
  }
  auto sim = ParseAnalysisRequest(with(bodies[1], "-0.0"), Limits{});
  ASSERT_TRUE(sim.has_value());
  EXPECT_FALSE(std::signbit(sim.value()->request().simulate.start.y_ft));
  EXPECT_FALSE(std::signbit(sim.value()->request().simulate.start.psi_rad));
}

TEST(Canonicalize, IsAFixedPointAndIgnoresSpelledOutDefaults) {
  for (const char* kind : {"endpoints", "trajectories", "dispersal", "partition"}) {
    const json c = Canonicalize(ParseOk(Minimal(kind)));
    EXPECT_EQ(Canonicalize(ParseOk(c)).dump(), c.dump()) << kind;
  }
  json explicit_defaults = Minimal("dispersal");
  explicit_defaults["game"]["altitude_ft"] = 20000;
  explicit_defaults["game"]["model"] = "constant_velocity";
  explicit_defaults["search"] = {{"nu_samples", 60}};
  explicit_defaults["integration"] = {{"rtol", 1e-10}};
  EXPECT_EQ(Canonicalize(ParseOk(explicit_defaults)).dump(), Canonicalize(ParseOk(Minimal("dispersal"))).dump());
  // Keys are sorted in the dump (the cache key is byte-stable).
  const std::string dump = Canonicalize(ParseOk(Minimal("dispersal"))).dump();
  EXPECT_LT(dump.find("\"game\""), dump.find("\"integration\""));
  EXPECT_LT(dump.find("\"integration\""), dump.find("\"kind\""));
}

TEST(ParseAnalysisRequest, KindSpecificFields) {
  json e = Minimal("endpoints");
  e["nu"] = {-0.5, -0.05, 0.1};
  e["loci"] = {{"pk", {0.3, 0.5}}};
  e["forward_check_s"] = 2;
  const Parsed re = ParseOk(e);
  EXPECT_EQ(re.endpoints.nu.Values(), std::vector<double>({-0.5, -0.05, 0.1}));
  EXPECT_TRUE(re.endpoints.has_loci);
  EXPECT_TRUE(re.endpoints.loci_by_pk);
  EXPECT_EQ(re.endpoints.options.forward_check_s, 2.0);

  json t = Minimal("trajectories");
  t["end_points"] = {{{"nu", -0.05}, {"half_plane", "lower"}}, {{"nu", -1}, {"half_plane", "upper"}, {"branch", 1}}};
  t["stop"] = {{"q_crossing", 1}, {"box", {{"p_min_ft", -1000}}}};
  const Parsed rt = ParseOk(t);
  ASSERT_EQ(rt.trajectories.end_points.size(), 2u);
  EXPECT_EQ(rt.trajectories.end_points[0].half_plane, HalfPlane::kLower);
  EXPECT_EQ(rt.trajectories.end_points[0].branch, 0);
  EXPECT_EQ(rt.trajectories.end_points[1].branch, 1);
  ASSERT_TRUE(rt.trajectories.box.has_value());
  EXPECT_EQ(rt.trajectories.box->p_min_ft, -1000.0);
  EXPECT_EQ(rt.trajectories.box->p_max_ft, 30000.0);  // core's default

  json p = Minimal("partition");
  p["band"] = {{"nu", {{"min", -1}, {"max", 0}, {"count", 5}}}, {"bins", 10}};
  const Parsed rp = ParseOk(p);
  EXPECT_EQ(rp.band.nu.Values(), std::vector<double>({-1.0, -0.75, -0.5, -0.25, 0.0}));
  EXPECT_EQ(rp.band.options.band_bins, 10);
}

// ---- rejected requests --------------------------------------------------------------------

TEST(Validation, BadPursuerSpeeds) {
  const std::string field = "/game/pursuer/speed_ft_s";
  for (const json& bad : {json(-850), json(0), json("850"), json(nullptr), json::array({850}), json(-1e-300)}) {
    const auto vs = Violations(With(Minimal("endpoints"), field, bad));
    ASSERT_TRUE(HasViolation(vs, field, "must be a finite number > 0")) << bad;
    EXPECT_EQ(Find(vs, field)->value, bad);
  }
  json missing = Minimal("endpoints");
  missing["game"]["pursuer"].erase("speed_ft_s");
  const auto vs = Violations(missing);
  EXPECT_TRUE(HasViolation(vs, field, "is required"));
  EXPECT_TRUE(Find(vs, field)->value.is_null());
}

TEST(Validation, SpeedOutsideTheAircraftModelDomainStatesTheDomain) {
  const std::string field = "/game/pursuer/speed_ft_s";
  for (double speed : {2000.0, 353.0, 100.0, 934.0}) {
    const auto vs = Violations(With(Minimal("dispersal"), field, speed));
    ASSERT_TRUE(HasViolation(vs, field, "speed domain")) << speed;
    const std::string& rule = Find(vs, field)->rule;
    EXPECT_NE(rule.find("353.19"), std::string::npos) << rule;
    EXPECT_NE(rule.find("933.2"), std::string::npos) << rule;
  }
  // With a turn-limit override the aircraft model (and its domain) is not used.
  json lf = With(Minimal("dispersal"), field, 2000.0);
  lf["game"]["pursuer"]["load_factor_max"] = 5;
  EXPECT_TRUE(Parse(lf).has_value());
  EXPECT_TRUE(HasViolation(Violations(With(lf, field, 6000.0)), field, "<= 5000"));
  // The domain moves with altitude.
  json high = With(Minimal("dispersal"), "/game/altitude_ft", 35000);
  high["game"]["pursuer"]["speed_ft_s"] = 900;  // > Mach 0.9 at 35,000 ft (875.8 ft/s)
  EXPECT_TRUE(HasViolation(Violations(high), field, "speed domain at 35000 ft"));
}

TEST(Validation, PkOutsideTheOpenUnitInterval) {
  for (double pk : {0.0, 1.0, 1.5, -0.1}) {
    const auto vs = Violations(With(Minimal("endpoints"), "/game/target", {{"pk", pk}}));
    EXPECT_TRUE(HasViolation(vs, "/game/target/pk", "must be a finite number within (0, 1)")) << pk;
    EXPECT_EQ(Find(vs, "/game/target/pk")->value, pk);
  }
}

TEST(Validation, ContourOutsideItsInterval) {
  for (double a : {3000.0, 3500.0, 0.0, -5.0}) {
    const auto vs = Violations(With(Minimal("endpoints"), "/game/target", {{"contour_semi_minor_ft", a}}));
    EXPECT_TRUE(HasViolation(vs, "/game/target/contour_semi_minor_ft", "(0, zero_contour_semi_minor_ft) = (0, 3000)"))
        << a;
  }
  // The interval follows the contour model.
  json wide = With(Minimal("endpoints"), "/game/target",
                   {{"contour_semi_minor_ft", 3500}, {"contour_model", {{"zero_contour_semi_minor_ft", 4000}}}});
  EXPECT_TRUE(Parse(wide).has_value());
  // The contour must not contain E.
  json small_offset = With(Minimal("endpoints"), "/game/target",
                           {{"contour_semi_minor_ft", 2000}, {"contour_model", {{"offset_ft", 1500}}}});
  EXPECT_TRUE(HasViolation(Violations(small_offset), "/game/target/contour_model/offset_ft", "outside the contour"));
}

TEST(Validation, PkTooCloseToZeroHasNoContour) {
  // a = 3000·sqrt(1 − 1e-300) rounds to 3000 = a0: core would reject the game.
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/game/target", {{"pk", 1e-300}})),
                           "/game/target/pk", "too close to 0"));
  json loci = With(Minimal("endpoints"), "/loci", {{"pk", {0.5, 1e-300}}});
  EXPECT_TRUE(HasViolation(Violations(loci), "/loci/pk", "0 < semi-minor axis < min(offset_ft"));
}

TEST(Validation, BothPkAndContour) {
  const auto vs = Violations(With(Minimal("endpoints"), "/game/target", {{"pk", 0.5}, {"contour_semi_minor_ft", 2000}}));
  EXPECT_TRUE(HasViolation(vs, "/game/target", "exactly one of pk and contour_semi_minor_ft"));
  EXPECT_EQ(vs.size(), 1u);  // neither is also called an unknown field
}

TEST(Validation, NuRanges) {
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {{"min", 0.4}, {"max", -3}, {"count", 5}})),
                           "/nu/min", "min must be < max"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {{"min", -1}, {"max", -1}, {"count", 5}})),
                           "/nu/min", "min must be < max"));
  EXPECT_TRUE(HasViolation(
      Violations(With(Minimal("endpoints"), "/nu", {{"min", -3}, {"max", 0.4}, {"count", 1000000000}})), "/nu/count",
      "must be an integer within [2, 10000]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {{"min", -1e9}, {"max", 0.4}, {"count", 5}})),
                           "/nu/min", "within [-1000, 1000]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {{"min", -3}, {"max", 0.4}, {"count", 2.5}})),
                           "/nu/count", "integer"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {{"min", -3}, {"max", 0.4}})), "/nu/count",
                           "is required"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", "all")), "/nu", "must be an array"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", json::array())), "/nu", "1 to 10000 values"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {0.1, "x", 2e3})), "/nu/1", "finite number"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/nu", {0.1, "x", 2e3})), "/nu/2", "[-1000, 1000]"));
}

TEST(Validation, HugeNuList) {
  const auto vs = Violations(With(Minimal("endpoints"), "/nu", std::vector<double>(20000, -0.05)));
  EXPECT_TRUE(HasViolation(vs, "/nu", "must hold 1 to 10000 values (this one holds 20000)"));
  EXPECT_EQ(vs.size(), 1u);
  // Trajectories get at most 500 ν values (each gives up to ~4 trajectories).
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("trajectories"), "/nu", std::vector<double>(501, -0.05))), "/nu",
                           "1 to 500 values"));
}

TEST(Validation, UnknownKindListsTheKinds) {
  const auto vs = Violations(With(Minimal("endpoints"), "/kind", "capture"));
  EXPECT_TRUE(HasViolation(vs, "/kind", "must be one of: endpoints, trajectories, dispersal, partition"));
  EXPECT_EQ(Find(vs, "/kind")->value, "capture");
  json no_kind = Minimal("endpoints");
  no_kind.erase("kind");
  no_kind["nu"] = {-0.05};  // not called unknown: it cannot be judged without a kind
  const auto vs2 = Violations(no_kind);
  EXPECT_TRUE(HasViolation(vs2, "/kind", "is required"));
  EXPECT_EQ(vs2.size(), 1u);
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/kind", 3)), "/kind", "must be one of"));
}

TEST(Validation, UnknownFieldsAnywhere) {
  const auto colour = Violations(With(Minimal("endpoints"), "/colour", "red"));
  ASSERT_TRUE(HasViolation(colour, "/colour", "unknown field"));
  EXPECT_EQ(Find(colour, "/colour")->rule, "unknown field");
  EXPECT_EQ(Find(colour, "/colour")->value, "red");
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/game/pursuer/spede_ft_s", 850)),
                           "/game/pursuer/spede_ft_s", "unknown field"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/game/target", {{"pk", 0.5}, {"contour_model", {{"k", 2}}}})),
                           "/game/target/contour_model/k", "unknown field"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/search/nu_step", 0.1)), "/search/nu_step",
                           "unknown field"));
  // A field of another kind is unknown here, and says so.
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/nu", {-0.05})), "/nu",
                           "unknown field (not used by kind dispersal)"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/integration", {{"rtol", 1e-9}})), "/integration",
                           "unknown field"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/integration", {{"horizon_s", 10}})),
                           "/integration/horizon_s", "unknown field (kind dispersal sets its horizons in search.horizon_s)"));
}

TEST(Validation, DuplicateKeys) {
  const auto vs = Violations(std::string(
      R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850,"speed_ft_s":-1},"evader":{"speed_ft_s":780}}})"));
  EXPECT_TRUE(HasViolation(vs, "/game/pursuer/speed_ft_s", "duplicate key"));
  EXPECT_TRUE(HasViolation(Violations(std::string(R"({"kind":"endpoints","kind":"dispersal"})")), "/kind",
                           "duplicate key"));
}

TEST(Validation, MalformedJson) {
  for (const std::string& body :
       {std::string(""), std::string(R"({"kind":"endpoints","game":{)"), std::string(R"({"kind":"endpoints"} trailing)")}) {
    EXPECT_TRUE(HasViolation(Violations(body), "", "malformed JSON")) << body;
  }
  EXPECT_TRUE(HasViolation(Violations(std::string(R"({"kind":"endpoints","game":{"altitude_ft":1e400}})")), "",
                           "number out of range"));
  std::string pointer = "/kind";  // the object is level 1, the 33rd level is /kind + 31 × /0
  for (int i = 0; i < 31; ++i) pointer += "/0";
  EXPECT_TRUE(HasViolation(Violations(std::string(R"({"kind":)") + std::string(1000, '[') + std::string(1000, ']') + "}"),
                           pointer, "nesting deeper than 32"));
  EXPECT_TRUE(HasViolation(Violations(std::string("[1, 2]")), "", "must be a JSON object"));
  EXPECT_TRUE(HasViolation(Violations(std::string("\"endpoints\"")), "", "must be a JSON object"));
}

TEST(Validation, UnsupportedModel) {
  // variable_velocity is accepted by every kind (tests/api/vv_test.cc, capture_kinds_test.cc).
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/game/model", "cv")), "/game/model",
                           "must be \"constant_velocity\""));
}

TEST(Validation, CollectsEveryViolation) {
  json doc = With(Minimal("dispersal"), "/game/pursuer/speed_ft_s", -850);
  doc["game"]["target"] = {{"pk", 1.5}};
  doc["game"]["altitude_ft"] = 50000;
  doc["search"] = {{"nu_min", -0.01}, {"nu_max", -0.5}, {"max_dwell_s", 0}};
  doc["integration"] = {{"rtol", 0.1}, {"max_steps", 0}};
  doc.erase("kind");
  doc["kind"] = "dispersal";
  const auto vs = Violations(doc);
  EXPECT_TRUE(HasViolation(vs, "/game/pursuer/speed_ft_s", "> 0"));
  EXPECT_TRUE(HasViolation(vs, "/game/target/pk", "(0, 1)"));
  EXPECT_TRUE(HasViolation(vs, "/game/altitude_ft", "within [0, 35000]"));
  EXPECT_TRUE(HasViolation(vs, "/search/nu_min", "min must be < max"));
  EXPECT_TRUE(HasViolation(vs, "/search/max_dwell_s", "(0, 600]"));
  EXPECT_TRUE(HasViolation(vs, "/integration/rtol", "[1e-13, 0.001]"));
  EXPECT_TRUE(HasViolation(vs, "/integration/max_steps", "[1, 10000000]"));
  EXPECT_EQ(vs.size(), 7u);
}

TEST(Validation, TurnLimitRules) {
  json both = Minimal("dispersal");
  both["game"]["evader"]["load_factor_max"] = 2.5;
  both["game"]["evader"]["turn_rate_rad_s"] = 0.1;
  EXPECT_TRUE(HasViolation(Violations(both), "/game/evader/turn_rate_rad_s", "at most one turn-limit override"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/game/evader/load_factor_max", 1)),
                           "/game/evader/load_factor_max", "> 1 and <= 20"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/game/evader/turn_rate_rad_s", 0)),
                           "/game/evader/turn_rate_rad_s", "(0, 5]"));
  json lf_and_aircraft = With(Minimal("dispersal"), "/game/evader/load_factor_max", 2.5);
  lf_and_aircraft["game"]["evader"]["aircraft"] = {{"weight_lb", 30000}};
  EXPECT_TRUE(HasViolation(Violations(lf_and_aircraft), "/game/evader/aircraft", "must not be given together"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/game/evader/aircraft", {{"pilot_load_limit", 1}})),
                           "/game/evader/aircraft/pilot_load_limit", "> 1"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/game/evader/aircraft", {{"mass_kg", 1}})),
                           "/game/evader/aircraft/mass_kg", "unknown field"));
}

TEST(Validation, KindSpecificRules) {
  json t = Minimal("trajectories");
  t["nu"] = {-0.05};
  t["end_points"] = {{{"nu", -0.05}, {"half_plane", "upper"}}};
  EXPECT_TRUE(HasViolation(Violations(t), "/end_points", "must not be given together with nu"));
  t.erase("nu");
  t["end_points"][0]["half_plane"] = "left";
  t["end_points"][0]["branch"] = -1;
  auto vs = Violations(t);
  EXPECT_TRUE(HasViolation(vs, "/end_points/0/half_plane", "\"upper\" or \"lower\""));
  EXPECT_TRUE(HasViolation(vs, "/end_points/0/branch", "[0, 1000]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("trajectories"), "/stop/box", {{"p_min_ft", 10}, {"p_max_ft", -10}})),
                           "/stop/box/p_min_ft", "min must be < max"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("trajectories"), "/stop/q_crossing", 1001)), "/stop/q_crossing",
                           "[0, 1000]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("trajectories"), "/integration", {{"sample_spacing_s", 1e-5}})),
                           "/integration/sample_spacing_s", "at most 100000 samples per trajectory"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("trajectories"), "/integration", {{"sample_spacing_s", 100}})),
                           "/integration/sample_spacing_s", "must be <= integration.horizon_s"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("trajectories"), "/integration", {{"horizon_s", 3601}})),
                           "/integration/horizon_s", "(0, 3600]"));
  json many = With(Minimal("trajectories"), "/nu", std::vector<double>(500, -0.05));
  many["integration"] = {{"sample_spacing_s", 0.01}};
  EXPECT_TRUE(HasViolation(Violations(many), "/integration/sample_spacing_s", "at most 250000"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/search/nu_max", 0.1)), "/search/nu_max",
                           "[-1000, 0)"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("dispersal"), "/search/nu_samples", 1)), "/search/nu_samples",
                           "[2, 2000]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("partition"), "/band/bins", 0)), "/band/bins", "[1, 1000]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/forward_check_s", 0)), "/forward_check_s", "(0, 60]"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/loci", {{"pk", {0.5}}, {"contour_semi_minor_ft", {1}}})),
                           "/loci", "exactly one of"));
  EXPECT_TRUE(HasViolation(
      Violations(With(Minimal("endpoints"), "/loci", {{"contour_semi_minor_ft", {{"min", 500}, {"max", 3000}, {"count", 5}}}})),
      "/loci/contour_semi_minor_ft/max", "(0, 3000)"));
  EXPECT_TRUE(HasViolation(Violations(With(Minimal("endpoints"), "/loci", {{"pk", {0.5, 1.0}}})), "/loci/pk/1", "(0, 1)"));
  EXPECT_TRUE(HasViolation(
      Violations(With(Minimal("endpoints"), "/loci", {{"contour_semi_minor_ft", {{"min", 500}, {"max", 2500}, {"count", 1000}}}})),
      "/loci", "<= 20000"));
}

TEST(Validation, SizeLimitIsAParameter) {
  Limits small;
  small.max_body_bytes = 10;
  auto r = ParseAnalysisRequest(Minimal("endpoints").dump(), small);
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(HasViolation(r.error(), "", "too large"));
}

TEST(Validation, ManyViolationsAreCapped) {
  std::vector<json> bad(5000, "x");
  const auto vs = Violations(With(Minimal("endpoints"), "/nu", bad));
  EXPECT_EQ(vs.size(), 101u);
  EXPECT_TRUE(HasViolation(vs, "", "4900 more violations not listed"));
}

// A violation echoes its value only when it is small: a rejected body must not cost a copy
// of a large value per violation (a batch's base repeats it in every item).
TEST(Validation, LargeValuesAreNotEchoed) {
  json big = json::array();
  for (int i = 0; i < 1000; ++i) big.push_back(i);
  const std::vector<Violation> vs =
      Violations(With(With(Minimal("endpoints"), "/bogus", big), "/small", json::array({1, 2, 3})));
  ASSERT_TRUE(HasViolation(vs, "/bogus", "unknown field"));
  ASSERT_TRUE(HasViolation(vs, "/small", "unknown field"));
  for (const Violation& v : vs) {
    if (v.field == "/bogus") {
      EXPECT_TRUE(v.value.is_null());
    } else if (v.field == "/small") {
      EXPECT_EQ(v.value, json::array({1, 2, 3}));
    }
  }
  EXPECT_TRUE(EchoedValue(std::string(1001, 'x')).is_null());
  EXPECT_EQ(EchoedValue(std::string(1000, 'x')), std::string(1000, 'x'));
}


// Every request in examples/ (the README's and api/README.md's) is valid as shipped.
TEST(Validation, EveryShippedExampleIsAValidRequest) {
  const std::filesystem::path dir = std::filesystem::path(PKB_TEST_DATA_DIR) / ".." / ".." / "examples";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    // A batch body (POST /v1/batches), not a request: cost_test.cc validates those.
    if (entry.path().stem().extension() == ".batch") continue;
    std::ifstream in(entry.path());
    const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto r = ParseAnalysisRequest(body, Limits{});
    EXPECT_TRUE(r.has_value()) << entry.path() << ": "
                               << (r.has_value() ? std::string() : FormatViolation(r.error().front()));
    ++count;
  }
  EXPECT_GE(count, 7);
}

}  // namespace
}  // namespace pkbarrier::api
