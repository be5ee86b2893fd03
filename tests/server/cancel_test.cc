// What cancelling means when identical requests share one computation (issue 12), what an
// operation says once the cache has evicted its result, what the list carries, ids of
// another run, Prefer per RFC 7240, and slots freed when a waiting client hangs up.
#include "support/raw_http.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

using testing::RawConnection;

json Get(httplib::Client& c, const std::string& path) { return json::parse(c.Get(path.c_str())->body); }

TEST(Cancel, OneClientsCancelLeavesAnotherOperationOnTheSameComputationRunning) {
  std::atomic<int> calls{0};
  TestServer s({}, SlowAnalysis(1500, &calls));
  auto c = s.Client();
  auto a = PostJson(c, "/v1/analyses", kEndpoints);
  auto b = PostJson(c, "/v1/analyses", kEndpoints);  // joins a's computation
  ASSERT_EQ(a->status, 202);
  ASSERT_EQ(b->status, 202);
  const std::string la = a->get_header_value("Location"), lb = b->get_header_value("Location");
  EXPECT_NE(la, lb);  // one operation per submission
  EXPECT_EQ(Metric(c, "pkbarrier_singleflight_joins_total"), 1.0);
  auto cancel = c.Post((la + ":cancel").c_str());
  ASSERT_EQ(cancel->status, 200);
  EXPECT_EQ(json::parse(cancel->body)["metadata"]["state"], "cancelled");
  // b still gets its result, from the one computation.
  const json done = PollDone(c, lb);
  EXPECT_EQ(done["metadata"]["state"], "succeeded");
  EXPECT_EQ(done["response"]["status"], "ok");
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(Get(c, la)["error"]["status"], 409);
  ExpectProblem(c.Post((lb + ":cancel").c_str()), 409);  // done: the cancel cannot take effect
}

TEST(Cancel, TheComputationStopsWhenEveryOperationOnItIsCancelled) {
  TestServer s({}, SlowAnalysis(20000));
  auto c = s.Client();
  auto a = PostJson(c, "/v1/analyses", kEndpoints);
  auto b = PostJson(c, "/v1/analyses", kEndpoints);
  while (s.service().BusyWorkers() == 0) std::this_thread::sleep_for(1ms);
  ASSERT_EQ(c.Post((a->get_header_value("Location") + ":cancel").c_str())->status, 200);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(s.service().BusyWorkers(), 1);  // b still wants it
  ASSERT_EQ(c.Post((b->get_header_value("Location") + ":cancel").c_str())->status, 200);
  const auto t0 = std::chrono::steady_clock::now();
  while (s.service().BusyWorkers() > 0 && std::chrono::steady_clock::now() - t0 < 15s) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(s.service().BusyWorkers(), 0);
  // A new identical request does not join the stopped computation: it starts another.
  auto again = PostJson(c, "/v1/analyses", kEndpoints);
  ASSERT_EQ(again->status, 202);
  EXPECT_NE(Get(c, again->get_header_value("Location"))["metadata"]["state"], "cancelled");
  c.Post((again->get_header_value("Location") + ":cancel").c_str());
}

// A cancel that is accepted takes effect, even when the computation does not notice it
// and finishes: the operation stays cancelled (the finished result is still cached).
TEST(Cancel, AnAcceptedCancelTakesEffectEvenIfTheComputationFinishes) {
  AnalysisGate gate;  // the computation, deaf to the cancel, finishes only after it
  TestServer s({}, GatedAnalysis(&gate, /*cancellable=*/false));
  OpenOnExit release{gate};
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kEndpoints);
  ASSERT_EQ(r->status, 202);
  const std::string location = r->get_header_value("Location");
  ASSERT_TRUE(WaitUntil([&] { return gate.entered.load() == 1; }));
  ASSERT_EQ(c.Post((location + ":cancel").c_str())->status, 200);
  gate.Open();
  while (s.service().BusyWorkers() > 0) std::this_thread::sleep_for(5ms);
  const json op = Get(c, location);
  EXPECT_EQ(op["metadata"]["state"], "cancelled");
  EXPECT_EQ(op["error"]["type"], "https://pkbarrier.dev/problems/cancelled");
  EXPECT_FALSE(op.contains("response"));
  ExpectProblem(c.Post((location + ":cancel").c_str()), 409);
}

// A queued operation that the shutdown cancels says so (503 shutdown), not 409.
TEST(Cancel, AQueuedOperationCancelledByTheShutdownReportsTheShutdown) {
  ServerConfig config;
  config.workers = 1;
  TestServer s(config, SlowAnalysis(3000));
  auto c = s.Client();
  auto running = PostJson(c, "/v1/analyses", Endpoints(40));
  while (s.service().BusyWorkers() == 0) std::this_thread::sleep_for(1ms);
  auto queued = PostJson(c, "/v1/analyses", Endpoints(41));
  ASSERT_EQ(queued->status, 202);
  s.service().Shutdown(0s);
  for (const std::string& location : {running->get_header_value("Location"), queued->get_header_value("Location")}) {
    const json op = Get(c, location);
    EXPECT_EQ(op["metadata"]["state"], "cancelled");
    EXPECT_EQ(op["error"]["status"], 503) << op;
    EXPECT_EQ(op["error"]["type"], "https://pkbarrier.dev/problems/shutdown");
  }
}

// Operations hold the result's hash only: once the cache no longer has the result (here
// it keeps nothing), the operation says so, and no listing carries results.
TEST(Operations, AnOperationWhoseResultWasEvictedSaysSo) {
  ServerConfig config;
  config.cache_bytes = 1;  // every result is larger: none is kept
  TestServer s(config);
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kEndpoints);
  ASSERT_EQ(r->status, 202);
  const json op = PollDone(c, r->get_header_value("Location"));
  EXPECT_EQ(op["metadata"]["state"], "succeeded");
  EXPECT_EQ(op["metadata"]["result_status"], "ok");
  EXPECT_FALSE(op.contains("response"));
  EXPECT_EQ(op["error"]["type"], "https://pkbarrier.dev/problems/result-evicted");
  EXPECT_EQ(op["error"]["status"], 410);
  EXPECT_EQ(op["error"]["result_hash"], op["metadata"]["result_hash"]);
  ExpectProblem(c.Get(("/v1/results/" + op["metadata"]["result_hash"].get<std::string>()).c_str()), 404);
  ExpectProblem(PostJson(c, "/v1/analyses", Endpoints(7), {{"Prefer", "wait=20"}}), 410);
}

// Backpressure instead of loss (issue 12): a finished result is held for its first reader,
// and while results nobody has fetched fill the cache new work is refused with 429
// results-unfetched (Retry-After), so no accepted operation loses its result before it is
// read. Fetching them makes room again.
TEST(Operations, UnfetchedResultsRefuseNewWorkInsteadOfBeingEvicted) {
  ServerConfig config;
  config.cache_bytes = 100000;  // a few endpoints results (each ~10-30 kB with its end-point set)
  TestServer s(config);
  auto c = s.Client();
  auto wait_done = [&](const std::string& location) {  // without reading the result
    const auto op = s.service().GetOperation(location.substr(location.rfind('/') + 1));
    ASSERT_TRUE(op);
    for (int i = 0; i < 2000 && !op->Snapshot().done(); ++i) std::this_thread::sleep_for(5ms);
    ASSERT_TRUE(op->Snapshot().done());
  };
  std::vector<std::string> accepted;
  std::optional<httplib::Result> refused;
  for (int i = 0; i < 200 && !refused; ++i) {
    auto r = PostJson(c, "/v1/analyses", Endpoints(10 + i));
    ASSERT_TRUE(r);
    if (r->status == 429) {
      refused.emplace(std::move(r));
      break;
    }
    ASSERT_EQ(r->status, 202) << r->body;
    // An operation done by the time of the 202 carries its result in it: that was its read.
    if (!json::parse(r->body).contains("response")) accepted.push_back(r->get_header_value("Location"));
    wait_done(r->get_header_value("Location"));
  }
  ASSERT_TRUE(refused) << "200 unread results never filled a 100 kB cache";
  ASSERT_GE(accepted.size(), 1u);
  ExpectProblem(*refused, 429);
  EXPECT_EQ((*refused)->get_header_value("Retry-After"), "5");
  const json problem = json::parse((*refused)->body);
  EXPECT_EQ(problem["type"], "https://pkbarrier.dev/problems/results-unfetched");
  EXPECT_GT(problem["held_bytes"].get<double>(), 0.0);
  EXPECT_GT(problem["held_bytes"].get<double>() + problem["reserved_bytes"].get<double>() +
                problem["predicted_bytes"].get<double>(),
            problem["held_limit_bytes"].get<double>());
  EXPECT_EQ(problem["held_limit_bytes"], 75000);  // three quarters: the rest for results already read
  EXPECT_EQ(problem["cache_bytes"], 100000);
  // A batch is refused the same way, whole.
  const json batch = {{"items", {json::parse(Endpoints(500)), json::parse(Endpoints(501))}}};
  auto b = PostJson(c, "/v1/batches", batch.dump());
  ExpectProblem(b, 429);
  EXPECT_EQ(json::parse(b->body)["type"], "https://pkbarrier.dev/problems/results-unfetched");
  // Every accepted operation whose result was not read yet still has it: none was evicted
  // before its first read.
  for (const std::string& location : accepted) {
    const json op = Get(c, location);
    EXPECT_EQ(op["metadata"]["state"], "succeeded") << location;
    EXPECT_TRUE(op.contains("response")) << location << ": " << op.value("error", json()).dump();
  }
  // Read, they make room: the refused request is accepted now.
  EXPECT_EQ(s.service().cache().HeldBytes(), 0u);
  auto again = PostJson(c, "/v1/analyses", Endpoints(5), {{"Prefer", "wait=20"}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200) << again->body;
}

TEST(Operations, ListsCarryNoResults) {
  TestServer s;
  auto c = s.Client();
  for (int i = 0; i < 3; ++i) ASSERT_EQ(PostJson(c, "/v1/analyses", Endpoints(5 + i), {{"Prefer", "wait=20"}})->status, 200);
  const json page = Get(c, "/v1/operations?page_size=1000");
  ASSERT_EQ(page["operations"].size(), 3u);
  for (const json& op : page["operations"]) {
    EXPECT_TRUE(op["done"].get<bool>());
    EXPECT_FALSE(op.contains("response"));
    EXPECT_FALSE(op.contains("error"));
    EXPECT_EQ(op["metadata"]["result_status"], "ok");
  }
}

// Ids carry their run's start time: a 404 tells an id of another run (lost with it) from
// one of this run.
TEST(Operations, AnIdOfAnotherRunIsA404ThatSaysSo) {
  TestServer s;
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=20"}});
  const std::string id = r->get_header_value("Location").substr(15);
  ASSERT_EQ(id.size(), 28u);
  const std::string earlier = "000000000001" + id.substr(12), unknown = id.substr(0, 12) + "0123456789abcdef";
  for (const std::string& path : {"/v1/operations/" + earlier, "/v1/batches/" + earlier}) {
    auto nf = c.Get(path.c_str());
    ExpectProblem(nf, 404);
    const json p = json::parse(nf->body);
    EXPECT_EQ(p["type"], "https://pkbarrier.dev/problems/from-another-run") << path;
    EXPECT_EQ(p["id_run_start"], "1970-01-01T00:00:00.001Z");
  }
  auto nf = c.Get(("/v1/operations/" + unknown).c_str());
  ExpectProblem(nf, 404);
  EXPECT_EQ(json::parse(nf->body)["type"], "https://pkbarrier.dev/problems/not-found");
  EXPECT_NE(json::parse(nf->body)["detail"].get<std::string>().find("this run"), std::string::npos);
}

// RFC 7240: case-insensitive tokens, quoted values, several preferences; the applied wait
// is the capped one; an unknown preference is ignored.
TEST(Operations, PreferIsReadPerRfc7240AndPreferenceAppliedEchoesTheWaitApplied) {
  TestServer s;
  auto c = s.Client();
  auto quoted = PostJson(c, "/v1/analyses", Endpoints(8), {{"Prefer", R"(respond-async, WAIT = "20"; x=y)"}});
  EXPECT_EQ(quoted->status, 200);
  EXPECT_EQ(quoted->get_header_value("Preference-Applied"), "wait=20");
  auto capped = PostJson(c, "/v1/analyses", Endpoints(9), {{"Prefer", "wait=100000"}});
  EXPECT_EQ(capped->status, 200);
  EXPECT_EQ(capped->get_header_value("Preference-Applied"), "wait=60");
  auto other = PostJson(c, "/v1/analyses", Endpoints(10), {{"Prefer", "handling=lenient"}});
  EXPECT_EQ(other->status, 202);
  EXPECT_FALSE(other->has_header("Preference-Applied"));
}

// Waiting clients that hang up free their slots: with 4 HTTP threads (2 may wait), two
// abandoned long-polls no longer block a new event stream.
TEST(Operations, AClientThatHangsUpFreesItsWaitSlot) {
  ServerConfig config;
  config.http_threads = 4;
  TestServer s(config, SlowAnalysis(30000));
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kEndpoints);
  const std::string location = r->get_header_value("Location");
  auto stream_status = [&] {
    RawConnection sse(s.port());
    sse.Send("GET " + location + "/events HTTP/1.1\r\nHost: a\r\n\r\n");
    // A stream does not end: what arrived within a second has its status line.
    const std::string got = sse.ReadUntilClosed(std::chrono::seconds(1));
    return got.rfind("HTTP/1.1 ", 0) == 0 ? std::atoi(got.c_str() + 9) : -1;
  };
  {
    std::vector<RawConnection> waiting;
    for (int i = 0; i < 2; ++i) {
      waiting.emplace_back(s.port());
      waiting.back().Send("GET " + location + "?wait=60s HTTP/1.1\r\nHost: a\r\n\r\n");
    }
    // Once both waits hold their slots (a probe stream sent earlier would take a slot
    // itself and knock a wait out), a stream is refused.
    ASSERT_TRUE(WaitUntil([&] { return Metric(c, "pkbarrier_http_threads_held") == 2.0; }));
    EXPECT_EQ(stream_status(), 503);
  }  // the two clients hang up
  int status = 0;
  for (const auto until = std::chrono::steady_clock::now() + 10s; std::chrono::steady_clock::now() < until;) {
    if ((status = stream_status()) == 200) break;
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(status, 200);
  c.Post((location + ":cancel").c_str());
}

TEST(Cancel, ABatchCancelCancelsItsOperations) {
  TestServer s({}, SlowAnalysis(20000));
  auto c = s.Client();
  json batch = {{"items", {json::parse(Endpoints(11)), json::parse(Endpoints(12)), json::parse(Endpoints(13))}}};
  auto r = PostJson(c, "/v1/batches", batch.dump());
  ASSERT_EQ(r->status, 202);
  const std::string location = r->get_header_value("Location");
  auto cancel = c.Post((location + ":cancel").c_str());
  ASSERT_EQ(cancel->status, 200) << cancel->body;
  const json doc = json::parse(cancel->body);
  EXPECT_TRUE(doc["done"].get<bool>());
  EXPECT_EQ(doc["counts"]["cancelled"], 3);
  for (const json& item : doc["items"]) EXPECT_EQ(item["error"]["status"], 409);
  ExpectProblem(c.Post((location + ":cancel").c_str()), 409);
  ExpectProblem(c.Post("/v1/batches/nope:cancel"), 404);
  const auto t0 = std::chrono::steady_clock::now();
  while (s.service().BusyWorkers() > 0 && std::chrono::steady_clock::now() - t0 < 15s) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(s.service().BusyWorkers(), 0);
}

}  // namespace
}  // namespace pkbarrier::server
