// Operations: cancellation, deadlines, the bounded queue, paging, graceful shutdown.
#include "test_server.h"

namespace pkbarrier::server {
namespace {

// The worker stops: the computation ends as cancelled (it saw the token), not as a
// finished analysis, and nothing is cached. How fast it stops is a benchmark figure
// (bench/cancel_latency.cc), not asserted here: load cannot break this test.
TEST(Server, CancelStopsTheWorker) {
  TestServer s;
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kSlowPartition);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202);
  const std::string location = r->get_header_value("Location");
  // Wait until it really runs.
  for (int i = 0; i < 1000; ++i) {
    const json op = json::parse(c.Get(location.c_str())->body);
    if (op["metadata"]["state"] == "running" && op["metadata"]["progress"].get<double>() > 0) break;
    std::this_thread::sleep_for(5ms);
  }
  auto op = s.service().GetOperation(location.substr(15));
  ASSERT_TRUE(op);
  ASSERT_FALSE(op->Snapshot().done());
  auto cancel = c.Post((location + ":cancel").c_str());
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 200);
  // Accepted, so it has taken effect: the answer already shows the operation cancelled.
  EXPECT_EQ(json::parse(cancel->body)["metadata"]["state"], "cancelled");
  const auto t0 = std::chrono::steady_clock::now();
  while (s.service().BusyWorkers() > 0 && std::chrono::steady_clock::now() - t0 < 60s) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(s.service().BusyWorkers(), 0);
  EXPECT_EQ(Metric(c, "pkbarrier_computations_total", {{"kind", "partition"}, {"outcome", "cancelled"}}), 1.0);
  EXPECT_EQ(Metric(c, "pkbarrier_computations_total", {{"kind", "partition"}, {"outcome", "ok"}}), 0.0);
  const json done = PollDone(c, location);
  EXPECT_EQ(done["metadata"]["state"], "cancelled");
  EXPECT_TRUE(done.contains("error"));
  EXPECT_FALSE(done.contains("response"));
  ExpectProblem(c.Post((location + ":cancel").c_str()), 409);
  // A cancelled result is not cached: the same request computes again.
  auto again = PostJson(c, "/v1/analyses", kSlowPartition);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 202);
  c.Post((again->get_header_value("Location") + ":cancel").c_str());
}

TEST(Server, DeadlineFailsTheOperation) {
  ServerConfig config;
  config.deadline_s = 0.1;
  TestServer s(config, SlowAnalysis(60000));
  auto c = s.Client();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=30"}});
  ExpectProblem(r, 504);
  // Far sooner than the 60 s analysis: the deadline stopped it (a wide margin for a loaded machine).
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 20s);
  const json op = PollDone(c, r->get_header_value("Location"));
  EXPECT_EQ(op["metadata"]["state"], "failed");
  EXPECT_EQ(op["error"]["status"], 504);
}

TEST(Server, QueueFullAnswers429WithRetryAfter) {
  ServerConfig config;
  config.workers = 1;
  config.queue_capacity = 1;
  AnalysisGate gate;  // a runs until the queue has been seen full
  TestServer s(config, GatedAnalysis(&gate));
  OpenOnExit release{gate};
  auto c = s.Client();
  auto a = PostJson(c, "/v1/analyses", Endpoints(10));
  ASSERT_EQ(a->status, 202);
  ASSERT_TRUE(WaitUntil([&] { return gate.entered.load() == 1; }));  // a runs
  auto b = PostJson(c, "/v1/analyses", Endpoints(11));
  ASSERT_EQ(b->status, 202);  // b waits in the queue
  auto ready = c.Get("/readyz");
  EXPECT_EQ(ready->status, 503);
  auto full = PostJson(c, "/v1/analyses", Endpoints(12));
  ExpectProblem(full, 429);
  EXPECT_FALSE(full->get_header_value("Retry-After").empty());
  gate.Open();
  EXPECT_EQ(PollDone(c, b->get_header_value("Location"))["metadata"]["state"], "succeeded");
  EXPECT_EQ(c.Get("/readyz")->status, 200);
}


TEST(Server, ListOperationsIsPaged) {
  TestServer s;
  auto c = s.Client();
  for (int i = 0; i < 5; ++i) ASSERT_EQ(PostJson(c, "/v1/analyses", Endpoints(5 + i), {{"Prefer", "wait=10"}})->status, 200);
  auto page1 = json::parse(c.Get("/v1/operations?page_size=3")->body);
  ASSERT_EQ(page1["operations"].size(), 3u);
  ASSERT_TRUE(page1.contains("next_page_token"));
  auto page2 = json::parse(
      c.Get(("/v1/operations?page_size=3&page_token=" + page1["next_page_token"].get<std::string>()).c_str())->body);
  EXPECT_EQ(page2["operations"].size(), 2u);
  EXPECT_FALSE(page2.contains("next_page_token"));
  ExpectProblem(c.Get("/v1/operations?page_size=0"), 400);
}

TEST(Server, GracefulShutdownFinishesOperationsInFlight) {
  TestServer s({}, SlowAnalysis(200));
  auto c = s.Client();
  auto a = PostJson(c, "/v1/analyses", Endpoints(20));
  auto b = PostJson(c, "/v1/analyses", Endpoints(21));
  ASSERT_EQ(a->status, 202);
  ASSERT_EQ(b->status, 202);
  auto op_a = s.service().GetOperation(a->get_header_value("Location").substr(15));
  auto op_b = s.service().GetOperation(b->get_header_value("Location").substr(15));
  std::thread drain([&] { s.service().Shutdown(5s); });
  while (!s.service().draining()) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(c.Get("/readyz")->status, 503);
  ExpectProblem(PostJson(c, "/v1/analyses", Endpoints(22)), 503);
  drain.join();
  EXPECT_EQ(op_a->Snapshot().state, OperationState::kSucceeded);
  EXPECT_EQ(op_b->Snapshot().state, OperationState::kSucceeded);
  s.Stop();
}

TEST(Server, GracePeriodCancelsWhatDoesNotFinish) {
  TestServer s({}, SlowAnalysis(5000));
  auto c = s.Client();
  auto a = PostJson(c, "/v1/analyses", Endpoints(30));
  ASSERT_EQ(a->status, 202);
  auto op = s.service().GetOperation(a->get_header_value("Location").substr(15));
  const auto t0 = std::chrono::steady_clock::now();
  s.service().Shutdown(100ms);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_EQ(op->Snapshot().state, OperationState::kCancelled);
}


}  // namespace
}  // namespace pkbarrier::server
