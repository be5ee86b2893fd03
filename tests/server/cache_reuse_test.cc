// The analyses' DAG through the cache: a partition, a simulate and a capture region reuse
// the intermediates (dispersal, end points, value functions) cached by earlier requests.
#include "test_server.h"

namespace pkbarrier::server {
namespace {

// A partition reuses the cached dispersal result of its game (a cache hit, visible in the
// metrics), caches the end-point set and dispersal it computes for later requests, and
// its documents equal what RunAnalysis computes from scratch.
TEST(Server, PartitionReusesCachedIntermediates) {
  TestServer s;
  auto c = s.Client();
  const std::string game = R"({"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},"target":{"contour_semi_minor_ft":2000}})";
  const std::string dispersal = R"({"kind":"dispersal","game":)" + game + "}";
  const std::string partition = R"({"kind":"partition","game":)" + game + R"(,"band":{"nu":{"min":-1,"max":0.4,"count":15}}})";
  auto d = PostJson(c, "/v1/analyses", dispersal, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(d);
  ASSERT_EQ(d->status, 200);
  const double hits_before = Metric(c, "pkbarrier_cache_hits_total");
  auto p = PostJson(c, "/v1/analyses", partition, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(p);
  ASSERT_EQ(p->status, 200);
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits_total"), hits_before + 1.0);  // the dispersal dependency
  const auto parsed = api::ParseAnalysisRequest(partition, api::Limits{});
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(json::parse(p->body), api::RunAnalysis(*parsed.value(), RunContext{}).document);

  // The other way round: a partition for a new game caches its dispersal, so the
  // dispersal request is then answered from the cache at once, identical to a fresh one.
  const std::string game2 = R"({"pursuer":{"speed_ft_s":860},"evader":{"speed_ft_s":780},"target":{"contour_semi_minor_ft":2000}})";
  auto p2 = PostJson(c, "/v1/analyses", R"({"kind":"partition","game":)" + game2 + R"(,"band":{"nu":[-0.5,0.0,0.2]}})",
                     {{"Prefer", "wait=30"}});
  ASSERT_TRUE(p2);
  ASSERT_EQ(p2->status, 200);
  const std::string dispersal2 = R"({"kind":"dispersal","game":)" + game2 + "}";
  auto d2 = PostJson(c, "/v1/analyses", dispersal2, {});
  ASSERT_TRUE(d2);
  EXPECT_EQ(d2->status, 200);  // a cache hit, not 202
  const auto parsed2 = api::ParseAnalysisRequest(dispersal2, api::Limits{});
  ASSERT_TRUE(parsed2.has_value());
  EXPECT_EQ(json::parse(d2->body), api::RunAnalysis(*parsed2.value(), RunContext{}).document);
}

// The cache keys of a partition's dependencies keep the model: a variable-velocity
// partition never takes a constant-velocity dispersal from the cache (nor the reverse),
// while its own VV dispersal is cached for the VV dispersal request of the same game.
TEST(Server, VariableVelocityPartitionKeepsItsOwnDispersalInTheCache) {
  TestServer s;
  auto c = s.Client();
  // The same body but for the model; a search both models accept (ν < 0).
  const std::string rest = R"("pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},"target":{"contour_semi_minor_ft":2000}},)"
                           R"("search":{"nu_min":-0.2,"nu_max":-0.01,"nu_samples":39})";
  const std::string cv_game = R"({"model":"constant_velocity",)" + rest;
  const std::string vv_game = R"({"model":"variable_velocity",)" + rest;
  const std::string band = R"(,"band":{"nu":[-0.3,0.1,0.3]}})";
  auto run = [&](const std::string& body) {
    const auto parsed = api::ParseAnalysisRequest(body, api::Limits{});
    EXPECT_TRUE(parsed.has_value()) << body;
    return parsed.has_value() ? api::RunAnalysis(*parsed.value(), RunContext{}).document : json();
  };
  auto d = PostJson(c, "/v1/analyses", R"({"kind":"dispersal","game":)" + cv_game + "}", {{"Prefer", "wait=30"}});
  ASSERT_TRUE(d);
  ASSERT_EQ(d->status, 200);
  double hits = Metric(c, "pkbarrier_cache_hits_total");
  const std::string vv_partition = R"({"kind":"partition","game":)" + vv_game + band;
  auto vp = PostJson(c, "/v1/analyses", vv_partition, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(vp);
  ASSERT_EQ(vp->status, 200) << vp->body.substr(0, 300);
  EXPECT_EQ(Metric(c, "pkbarrier_cache_hits_total"), hits);  // no dependency found: the CV dispersal is not its own
  const json vp_doc = json::parse(vp->body);
  EXPECT_EQ(vp_doc["dispersal"]["method"], "nu_search");
  EXPECT_EQ(vp_doc, run(vv_partition));

  // Its VV dispersal was cached under the VV dispersal request's key.
  const std::string vv_dispersal = R"({"kind":"dispersal","game":)" + vv_game + "}";
  auto vd = PostJson(c, "/v1/analyses", vv_dispersal, {});
  ASSERT_TRUE(vd);
  EXPECT_EQ(vd->status, 200);  // a cache hit, not 202
  EXPECT_EQ(json::parse(vd->body), run(vv_dispersal));

  // A CV partition of the same body takes the CV dispersal (a hit), not the VV one.
  hits = Metric(c, "pkbarrier_cache_hits_total");
  const std::string cv_partition = R"({"kind":"partition","game":)" + cv_game + band;
  auto cp = PostJson(c, "/v1/analyses", cv_partition, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(cp);
  ASSERT_EQ(cp->status, 200);
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits_total"), hits + 1.0);
  const json cp_doc = json::parse(cp->body);
  EXPECT_FALSE(cp_doc.contains("model"));
  EXPECT_EQ(cp_doc, run(cv_partition));
}

TEST(Server, SimulateReusesTheCachedValueFunction) {
  TestServer s;
  auto c = s.Client();
  // A capture_region with the default outputs caches the value function a simulate of the
  // same game and computation depends on: the simulate then hits the cache (no solve).
  auto region = PostJson(c, "/v1/analyses", kCaptureRegion, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(region);
  ASSERT_EQ(region->status, 200) << region->body;
  const double hits = Metric(c, "pkbarrier_cache_hits_total");
  auto sim = PostJson(c, "/v1/analyses", kSimulate, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(sim);
  ASSERT_EQ(sim->status, 200) << sim->body;
  EXPECT_EQ(json::parse(sim->body)["outcome"], "captured");
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits_total"), hits + 1.0);  // the value-function dependency
  const auto parsed = api::ParseAnalysisRequest(kSimulate, api::Limits{});
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(json::parse(sim->body), api::RunAnalysis(*parsed.value(), RunContext{}).document);
  // A capture_region of the same computation with other outputs renders from the cached
  // value function too, and so does a simulate after it (one value function per computation).
  const std::string other_outputs = R"({"kind":"capture_region",)" PKB_AIR3D_GAME "," PKB_AIR3D_COMPUTATION
                                    R"(,"slices":{"psi_deg":[0,90]},"probe":[[0,0,0]]})";
  const double hits_before_outputs = Metric(c, "pkbarrier_cache_hits_total");
  auto outputs = PostJson(c, "/v1/analyses", other_outputs, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(outputs);
  ASSERT_EQ(outputs->status, 200) << outputs->body;
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits_total"), hits_before_outputs + 1.0);
  const auto parsed_outputs = api::ParseAnalysisRequest(other_outputs, api::Limits{});
  ASSERT_TRUE(parsed_outputs.has_value());
  EXPECT_EQ(json::parse(outputs->body), api::RunAnalysis(*parsed_outputs.value(), RunContext{}).document);
  // The other way round, for a new computation: other outputs first, then a simulate.
  const std::string computation2 =
      R"("grid":{"x_ft":{"min":-6,"max":20,"nodes":27},"y_ft":{"min":-10,"max":10,"nodes":21},"psi_nodes":24},"horizon_s":2.5)";
  auto first2 = PostJson(c, "/v1/analyses", R"({"kind":"capture_region",)" PKB_AIR3D_GAME "," + computation2 +
                                                R"(,"slices":{"psi_deg":[45]}})",
                         {{"Prefer", "wait=30"}});
  ASSERT_TRUE(first2);
  ASSERT_EQ(first2->status, 200) << first2->body;
  const double hits_before_sim2 = Metric(c, "pkbarrier_cache_hits_total");
  auto sim2 = PostJson(c, "/v1/analyses", R"({"kind":"simulate",)" PKB_AIR3D_GAME R"(,"capture_region":{)" + computation2 +
                                              R"(},"start":{"x_ft":9,"y_ft":0.5,"psi_rad":3.14159},"horizon_s":10})",
                       {{"Prefer", "wait=30"}});
  ASSERT_TRUE(sim2);
  ASSERT_EQ(sim2->status, 200) << sim2->body;
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits_total"), hits_before_sim2 + 1.0);
  // Bodies go out as stored even to a client that takes brotli (response_body.h): no
  // quality-11 compression of a result per request.
  auto plain = c.Get(sim->get_header_value("Content-Location").c_str(), {{"Accept-Encoding", "br, gzip"}});
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->status, 200);
  EXPECT_FALSE(plain->has_header("Content-Encoding"));
  EXPECT_EQ(plain->body, sim->body);
  // A bad level-set request names the field.
  auto bad = PostJson(c, "/v1/analyses", R"({"kind":"capture_region",)" PKB_AIR3D_GAME R"(,"scheme":{"spatial":"weno9"}})");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("/scheme/spatial"), std::string::npos);
}


// The variable-velocity value function (5-D) is shared the same way, and across start speeds:
// it does not depend on them (CaptureRegionRequestFor).
TEST(Server, VariableVelocitySimulateFromOtherStartSpeedsReusesTheValueFunction) {
  TestServer s;
  auto c = s.Client();
  const std::string game_at = R"("game":{"model":"variable_velocity","pursuer":{"speed_ft_s":)";
  const std::string rest = R"(},"evader":{"speed_ft_s":780},"target":{"pk":0.5555555555555556,"boresight_tolerance_deg":10}})";
  const std::string computation =
      R"("grid":{"x_ft":{"min":-9000,"max":-1000,"nodes":11},"y_ft":{"min":-6000,"max":6000,"nodes":13},"psi_nodes":19,)"
      R"("pursuer_speed_ft_s":{"min":700,"max":930,"nodes":5},"evader_speed_ft_s":{"min":650,"max":900,"nodes":5}},"horizon_s":3)";
  const std::string region_body = R"({"kind":"capture_region",)" + game_at + "850" + rest + "," + computation +
                                  R"(,"output":{"isosurface":false}})";
  auto region = PostJson(c, "/v1/analyses", region_body, {{"Prefer", "wait=60"}});
  ASSERT_TRUE(region);
  ASSERT_EQ(region->status, 200) << region->body;
  EXPECT_EQ(json::parse(region->body)["model"], "variable_velocity");
  const double hits = Metric(c, "pkbarrier_cache_hits_total");
  const std::string sim_body = R"({"kind":"simulate",)" + game_at + "800" + rest + R"(,"capture_region":{)" + computation +
                               R"(},"start":{"x_ft":-6000,"y_ft":800,"psi_rad":0.2},"horizon_s":2})";
  auto sim = PostJson(c, "/v1/analyses", sim_body, {{"Prefer", "wait=60"}});
  ASSERT_TRUE(sim);
  ASSERT_EQ(sim->status, 200) << sim->body;
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits_total"), hits + 1.0);  // the 5-D value function, computed for 850 ft/s
  const auto parsed = api::ParseAnalysisRequest(sim_body, api::Limits{});
  ASSERT_TRUE(parsed.has_value());
  const json direct = api::RunAnalysis(*parsed.value(), RunContext{}).document;
  EXPECT_EQ(json::parse(sim->body), direct);
  EXPECT_EQ(direct["trajectory"]["speeds"]["pursuer_ft_s"][0], 800.0);
}

// Following requests from the route to core: each resolves its game exactly once, at
// validation (api::GameResolutionCount counts every GameModel built from a request). The
// worker, its dependencies (the value function's request at other start speeds, the
// partition's dispersal and band), the cache and the response reuse the resolved game.
TEST(Server, EachRequestResolvesItsGameOnce) {
  TestServer s;
  auto c = s.Client();
  const std::string vv_region =
      R"({"kind":"capture_region","game":{"model":"variable_velocity","pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
      R"("target":{"pk":0.5555555555555556,"boresight_tolerance_deg":10}},)"
      R"("grid":{"x_ft":{"min":-9000,"max":-1000,"nodes":9},"y_ft":{"min":-6000,"max":6000,"nodes":9},"psi_nodes":13,)"
      R"("pursuer_speed_ft_s":{"min":700,"max":930,"nodes":5},"evader_speed_ft_s":{"min":650,"max":900,"nodes":5}},)"
      R"("horizon_s":2,"output":{"isosurface":false}})";
  const std::string partition =
      R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},"band":{"nu":[-0.5,0.0,0.2]}})";
  for (const std::string& body : {vv_region, partition}) {
    const std::uint64_t before = api::GameResolutionCount();
    auto r = PostJson(c, "/v1/analyses", body, {{"Prefer", "wait=60"}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
    EXPECT_EQ(api::GameResolutionCount() - before, 1u) << body;
    // A cache hit is validated (and so resolved) once more, and nothing else.
    const std::uint64_t again = api::GameResolutionCount();
    auto hit = PostJson(c, "/v1/analyses", body, {});
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->status, 200);
    EXPECT_EQ(api::GameResolutionCount() - again, 1u);
  }
}

}  // namespace
}  // namespace pkbarrier::server
