// POST /v1/analyses: every kind by each way of waiting (202 + poll, Prefer: wait, long-poll,
// events), cache hits and ETags, not-ok results, single flight and a failing worker.
#include "test_server.h"

namespace pkbarrier::server {
namespace {

TEST(Server, EachKindVia202AndPoll) {
  TestServer s;
  auto c = s.Client();
  for (const char* body : kEveryKind) {
    auto r = PostJson(c, "/v1/analyses", body);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    const std::string location = r->get_header_value("Location");
    ASSERT_EQ(location.rfind("/v1/operations/", 0), 0u);
    EXPECT_FALSE(r->get_header_value("Retry-After").empty());
    json op = PollDone(c, location);
    EXPECT_EQ(op["metadata"]["state"], "succeeded");
    EXPECT_EQ(op["metadata"]["progress"], 1.0);
    EXPECT_TRUE(op.contains("response"));
    EXPECT_FALSE(op.contains("error"));
    EXPECT_EQ(op["response"]["status"], "ok");
    EXPECT_EQ(op["response"]["kind"], op["metadata"]["kind"]);
    EXPECT_TRUE(op["metadata"].contains("start_time"));
    EXPECT_TRUE(op["metadata"].contains("end_time"));
  }
}

TEST(Server, EachKindViaPreferWait) {
  TestServer s;
  auto c = s.Client();
  for (const char* body : kEveryKind) {
    auto r = PostJson(c, "/v1/analyses", body, {{"Prefer", "wait=20"}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Preference-Applied"), "wait=20");
    const json result = json::parse(r->body);
    EXPECT_EQ(result["status"], "ok");
    EXPECT_EQ(r->get_header_value("ETag"), "\"" + r->get_header_value("Content-Location").substr(12) + "\"");
  }
}

TEST(Server, EachKindViaLongPoll) {
  TestServer s;
  auto c = s.Client();
  for (const char* body : kEveryKind) {
    auto r = PostJson(c, "/v1/analyses", body);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202);
    auto op = c.Get((r->get_header_value("Location") + "?wait=30s").c_str());
    ASSERT_TRUE(op);
    const json j = json::parse(op->body);
    EXPECT_TRUE(j["done"].get<bool>());
    EXPECT_EQ(j["response"]["status"], "ok");
  }
  auto bad = c.Get("/v1/operations/x?wait=soon");
  ExpectProblem(bad, 404);  // unknown operation is checked first
}

TEST(Server, EachKindViaServerSentEvents) {
  TestServer s;
  auto c = s.Client();
  for (const char* body : kEveryKind) {
    auto r = PostJson(c, "/v1/analyses", body);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202);
    auto events = c.Get((r->get_header_value("Location") + "/events").c_str());
    ASSERT_TRUE(events);
    EXPECT_EQ(events->status, 200);
    EXPECT_EQ(events->get_header_value("Content-Type"), "text/event-stream");
    EXPECT_NE(events->body.find("event: progress\n"), std::string::npos);
    const std::size_t done = events->body.find("event: done\ndata: ");
    ASSERT_NE(done, std::string::npos) << events->body.substr(0, 500);
    const std::string data = events->body.substr(done + 18, events->body.find('\n', done + 18) - done - 18);
    const json op = json::parse(data);
    EXPECT_EQ(op["metadata"]["state"], "succeeded");
  }
}


TEST(Server, CacheHitReturnsIdenticalResultAndEtag304) {
  TestServer s;
  auto c = s.Client();
  auto first = PostJson(c, "/v1/analyses", kDispersal, {{"Prefer", "wait=20"}});
  ASSERT_EQ(first->status, 200);
  // Same canonical request written differently (defaults spelled out, other key order).
  json variant = json::parse(kDispersal);
  variant["game"]["altitude_ft"] = 20000;
  variant["game"]["model"] = "constant_velocity";
  auto second = PostJson(c, "/v1/analyses", variant.dump());
  ASSERT_EQ(second->status, 200);  // a cache hit answers at once, without Prefer
  EXPECT_EQ(second->body, first->body);
  const std::string etag = first->get_header_value("ETag");
  EXPECT_EQ(second->get_header_value("ETag"), etag);
  const std::string location = first->get_header_value("Content-Location");
  auto result = c.Get(location.c_str());
  ASSERT_EQ(result->status, 200);
  EXPECT_EQ(result->body, first->body);
  EXPECT_EQ(result->get_header_value("ETag"), etag);
  EXPECT_EQ(result->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
  auto not_modified = c.Get(location.c_str(), {{"If-None-Match", etag}});
  EXPECT_EQ(not_modified->status, 304);
  EXPECT_TRUE(not_modified->body.empty());
  EXPECT_GE(Metric(c, "pkbarrier_computations_total", {{"kind", "dispersal"}, {"outcome", "ok"}}), 1.0);
  EXPECT_EQ(s.service().cache().Hits(), 1u);
  ExpectProblem(c.Get(("/v1/results/" + std::string(64, 'a')).c_str()), 404);
}

TEST(Server, NotOkResultIs422WithTheReasonAndIsCached) {
  TestServer s;
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kChapter7, {{"Prefer", "wait=20"}});
  ExpectProblem(r, 422);
  const json p = json::parse(r->body);
  EXPECT_EQ(p["result_status"], "no_solution");
  EXPECT_FALSE(p["detail"].get<std::string>().empty());
  auto again = PostJson(c, "/v1/analyses", kChapter7);
  ExpectProblem(again, 422);  // from the cache
  auto result = c.Get(again->get_header_value("Content-Location").c_str());
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(json::parse(result->body)["status"], "no_solution");
}

TEST(Server, SingleFlightSharesOneComputation) {
  std::atomic<int> calls{0};
  AnalysisGate gate;  // the computation runs until both requests are in
  TestServer s({}, GatedAnalysis(&gate, true, &calls));
  OpenOnExit release{gate};
  auto c1 = s.Client();
  auto c2 = s.Client();
  auto c3 = s.Client();
  std::optional<httplib::Result> r1, r2;
  std::thread t1([&] { r1.emplace(PostJson(c1, "/v1/analyses", kEndpoints, {{"Prefer", "wait=30"}})); });
  std::thread t2([&] { r2.emplace(PostJson(c2, "/v1/analyses", kEndpoints, {{"Prefer", "wait=30"}})); });
  EXPECT_TRUE(WaitUntil([&] { return Metric(c3, "pkbarrier_singleflight_joins_total") >= 1.0; }))
      << "the second request never joined the first one's computation";
  gate.Open();
  t1.join();
  t2.join();
  ASSERT_TRUE(*r1 && *r2);
  EXPECT_EQ((*r1)->status, 200);
  EXPECT_EQ((*r2)->status, 200);
  EXPECT_EQ((*r1)->body, (*r2)->body);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(Metric(c1, "pkbarrier_computations_total", {{"kind", "endpoints"}, {"outcome", "ok"}}), 1.0);
  EXPECT_EQ(Metric(c1, "pkbarrier_singleflight_joins_total"), 1.0);
}

TEST(Server, WorkerThatThrowsFailsOnlyThatOperation) {
  std::atomic<int> calls{0};
  AnalysisFunction analyze = [&calls](const api::ResolvedAnalysis& r, const RunContext& run) {
    if (calls++ == 0) throw api::InternalError("injected failure with secret text");
    return api::RunAnalysis(r, run);
  };
  TestServer s({}, analyze);
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=10"}});
  ExpectProblem(r, 500);
  EXPECT_EQ(r->body.find("secret"), std::string::npos);
  for (const auto& h : r->headers) EXPECT_EQ(h.second.find("secret"), std::string::npos);
  const json op = json::parse(c.Get(r->get_header_value("Location").c_str())->body);
  EXPECT_EQ(op["metadata"]["state"], "failed");
  // Not cached: the same request computes again, and succeeds.
  auto again = PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=10"}});
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(c.Get("/livez")->status, 200);
}


}  // namespace
}  // namespace pkbarrier::server
