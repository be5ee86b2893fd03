// The HTTP protocol around the routes: bad input as problem+json (raw sockets for what a
// client library will not send, tests/support), CORS, request ids, request metrics, the
// OpenAPI document.
#include "support/raw_http.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

TEST(Server, BadInputIsAlwaysProblemJson) {
  ServerConfig config;
  config.max_body_bytes = 64 * 1024;
  TestServer s(config);
  auto c = s.Client();
  const std::vector<std::string> bad_bodies = {
      "{not json",
      R"({"kind":"endpoints","game":"fast"})",
      R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":NaN}}})",
      R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":1e400},"evader":{"speed_ft_s":780}}})",
      R"({"kind":"endpoints","bogus":1,"game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}}})",
      R"({"kind":"endpoints","nu":[)" + std::string(20000, '1').replace(1, 0, "") + "]}",
      std::string(100, '[') + std::string(100, ']'),
      "",
  };
  for (const std::string& body : bad_bodies) {
    auto r = PostJson(c, "/v1/analyses", body);
    ExpectProblem(r, 400);
  }
  // Huge array within the payload limit.
  std::string huge = R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},"nu":[)";
  for (int i = 0; i < 12000; ++i) huge += (i ? ",0.1" : "0.1");
  huge += "]}";
  ExpectProblem(PostJson(c, "/v1/analyses", huge), 400);
  // Oversized body.
  ExpectProblem(PostJson(c, "/v1/analyses", std::string(100 * 1024, ' ')), 413);
  // Wrong content type.
  ExpectProblem(c.Post("/v1/analyses", kEndpoints, "text/plain"), 415);
  // Encoded body.
  ExpectProblem(c.Post("/v1/analyses", {{"Content-Encoding", "gzip"}}, "xx", "application/json"), 415);
  // Unknown route and wrong method.
  ExpectProblem(c.Get("/v2/nothing"), 404);
  auto wrong = c.Delete("/v1/analyses");
  ExpectProblem(wrong, 405);
  EXPECT_NE(wrong->get_header_value("Allow").find("POST"), std::string::npos);
  ExpectProblem(c.Get("/v1/operations/doesnotexist"), 404);
  // A chunked body, refused before it is read.
  testing::RawConnection raw(s.port());
  raw.Send("POST /v1/analyses HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
           "5\r\n{\"a\":\r\n0\r\n\r\n");
  const std::string chunked = raw.ReadUntilClosed(std::chrono::seconds(5));
  EXPECT_EQ(chunked.rfind("HTTP/1.1 411", 0), 0u) << chunked;
  EXPECT_NE(chunked.find("application/problem+json"), std::string::npos);
  // Still serving.
  EXPECT_EQ(c.Get("/livez")->status, 200);
  EXPECT_EQ(PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=10"}})->status, 200);
}

TEST(Server, CorsRequestIdsAndMetrics) {
  TestServer s;
  auto c = s.Client();
  auto pre = c.Options("/v1/analyses", {{"Origin", "http://dash"}, {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(pre);
  EXPECT_EQ(pre->status, 204);
  EXPECT_EQ(pre->get_header_value("Access-Control-Allow-Origin"), "*");
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Methods").find("POST"), std::string::npos);
  auto r = c.Get("/livez", {{"X-Request-Id", "abc-123"}});
  EXPECT_EQ(r->get_header_value("X-Request-Id"), "abc-123");
  EXPECT_NE(r->get_header_value("Access-Control-Expose-Headers").find("Location"), std::string::npos);
  EXPECT_EQ(c.Get("/v1/operations/abc")->status, 404);
  // Request metrics are recorded after the response is written, and each request of this
  // client has its own connection (so its own thread): poll briefly until both are counted.
  const std::map<std::string, std::string> not_found = {{"route", "/v1/operations/{id}"}, {"method", "GET"}, {"code", "404"}};
  const std::map<std::string, std::string> livez = {{"route", "/livez"}, {"method", "GET"}, {"code", "200"}};
  auto m = c.Get("/metrics");
  for (int i = 0; i < 500 && (MetricIn(m->body, "pkbarrier_http_requests_total", not_found) == 0 ||
                              MetricIn(m->body, "pkbarrier_http_requests_total", livez) == 0);
       ++i) {
    std::this_thread::sleep_for(10ms);
    m = c.Get("/metrics");
  }
  EXPECT_GE(MetricIn(m->body, "pkbarrier_http_requests_total", livez), 1.0);
  EXPECT_GE(MetricIn(m->body, "pkbarrier_http_requests_total", not_found), 1.0);
  EXPECT_NE(m->body.find("pkbarrier_queue_wait_seconds_bucket"), std::string::npos);
  EXPECT_NE(m->body.find("pkbarrier_queue_depth"), std::string::npos);
}

#ifdef PKB_TEST_HAVE_OPENAPI
TEST(Server, OpenApiDocumentDescribesEveryRoute) {
  TestServer s;
  auto c = s.Client();
  auto r = c.Get("/openapi.json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const json doc = json::parse(r->body);
  for (const char* path : {"/v1/analyses", "/v1/operations", "/v1/operations/{id}", "/v1/operations/{id}:cancel",
                           "/v1/operations/{id}/events", "/v1/results/{hash}", "/v1/results/{hash}/values.nc",
                           "/v1/results/{hash}/isosurface.ply", "/v1/results/{hash}/isosurface.vtk", "/v1/batches",
                           "/v1/batches/{id}", "/v1/batches/{id}:cancel", "/v1/batches/{id}/results",
                           "/v1/batches/{id}/summary", "/livez",
                           "/readyz", "/metrics", "/openapi.json"}) {
    EXPECT_TRUE(doc["paths"].contains(path)) << path;
  }
}
#endif


}  // namespace
}  // namespace pkbarrier::server
