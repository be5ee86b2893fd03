// Integration tests: a real server on 127.0.0.1:0 in-process and a real httplib::Client.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include "analysis_service.h"
#include "http_server.h"
#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/api/errors.h"
#if __has_include("pkbarrier/api/openapi.h")
#include "pkbarrier/api/openapi.h"
#define PKB_TEST_HAVE_OPENAPI 1
#endif
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {
namespace {

using json = nlohmann::json;
using namespace std::chrono_literals;

const char kEndpoints[] =
    R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"contour_semi_minor_ft":2000}},"nu":{"min":-1,"max":0.4,"count":15}})";
const char kDispersal[] =
    R"({"kind":"dispersal","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"pk":0.5555555555555556}}})";
const char kPartition[] =
    R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"contour_semi_minor_ft":2000}}})";
// The level-set kinds on a coarse air3D grid (about 0.1 s of solver time).
#define PKB_AIR3D_GAME \
  R"("game":{"pursuer":{"speed_ft_s":5,"turn_rate_rad_s":1},"evader":{"speed_ft_s":5,"turn_rate_rad_s":1},)" \
  R"("target":{"type":"circle","radius_ft":5}})"
#define PKB_AIR3D_COMPUTATION \
  R"("grid":{"x_ft":{"min":-6,"max":20,"nodes":27},"y_ft":{"min":-10,"max":10,"nodes":21},"psi_nodes":24},)" \
  R"("horizon_s":2.8)"
const char kCaptureRegion[] = R"({"kind":"capture_region",)" PKB_AIR3D_GAME "," PKB_AIR3D_COMPUTATION "}";
const char kSimulate[] = R"({"kind":"simulate",)" PKB_AIR3D_GAME R"(,"capture_region":{)" PKB_AIR3D_COMPUTATION
                         R"(},"start":{"x_ft":9,"y_ft":0.5,"psi_rad":3.14159},"horizon_s":10})";
const char kTrajectories[] =
    R"({"kind":"trajectories","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"pk":0.5555555555555556}},"end_points":[{"nu":-0.05,"half_plane":"upper","branch":0}],)"
    R"("stop":{"q_crossing":1},"integration":{"horizon_s":30,"sample_spacing_s":0.5}})";
// One request of each kind, for the tests that run every kind.
const char* const kEveryKind[] = {kEndpoints, kTrajectories, kDispersal, kPartition, kCaptureRegion, kSimulate};
// ~1.4 s of real numerics: for cancellation of a running worker.
const char kSlowPartition[] =
    R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"contour_semi_minor_ft":2000}},"search":{"nu_samples":2000,"dwell_samples":2000},)"
    R"("band":{"nu":{"min":-3,"max":0.4,"count":2000}}})";
const char kChapter7[] =
    R"({"kind":"dispersal","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780,)"
    R"("load_factor_max":2.5},"target":{"pk":0.5555555555555556}}})";

// A request that differs in a field, so that each call is a cache miss.
std::string Endpoints(int count) {
  json j = json::parse(kEndpoints);
  j["nu"]["count"] = count;
  return j.dump();
}

// Test-only analysis: sleeps `ms` in 5 ms slices, honouring cancellation, then runs the
// real analysis.
AnalysisFunction SlowAnalysis(int ms, std::atomic<int>* calls = nullptr) {
  return [ms, calls](const api::ResolvedAnalysis& r, const RunContext& run) {
    if (calls) ++*calls;
    for (int i = 0; i < ms / 5; ++i) {
      if (run.Cancelled()) return api::AnalysisResult{Status::kCancelled, "cancelled", json{{"status", "cancelled"}}};
      run.Progress(static_cast<double>(i) / (ms / 5.0));
      std::this_thread::sleep_for(5ms);
    }
    return api::RunAnalysis(r, run);
  };
}

class TestServer {
 public:
  explicit TestServer(ServerConfig config = {}, AnalysisFunction analyze = nullptr) : config_(config) {
    config_.host = "127.0.0.1";
    config_.port = 0;
    if (config_.workers == 0) config_.workers = 2;
    config_.keep_alive_s = 1;
    logger_ = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    ServiceOptions o;
    o.workers = config_.workers;
    o.queue_capacity = config_.queue_capacity;
    o.operation_ttl_s = config_.operation_ttl_s;
    o.deadline_s = config_.deadline_s;
    o.cache_bytes = config_.cache_bytes;
    o.analyze = std::move(analyze);
    o.logger = logger_;
    service_ = std::make_unique<AnalysisService>(o, &metrics_, std::make_unique<InMemoryJobQueue>(config_.queue_capacity),
                                                 std::make_unique<InMemoryOperationStore>(),
                                                 std::make_unique<LruResultCache>(config_.cache_bytes));
    RegisterServiceMetrics(&metrics_, *service_);
#ifdef PKB_TEST_HAVE_OPENAPI
    OpenApiProvider openapi = [] { return api::OpenApiDocument(); };
#else
    OpenApiProvider openapi = nullptr;
#endif
    http_ = std::make_unique<HttpServer>(config_, service_.get(), &metrics_, logger_, openapi);
    port_ = http_->Start();
  }
  ~TestServer() { Stop(); }
  void Stop() {
    if (http_) {
      service_->Shutdown(0s);
      http_->Stop();
      http_.reset();
    }
  }
  int port() const { return port_; }
  httplib::Client Client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(30, 0);
    return c;
  }
  AnalysisService& service() { return *service_; }
  HttpServer& http() { return *http_; }
  Metrics& metrics() { return metrics_; }

 private:
  ServerConfig config_;
  std::shared_ptr<spdlog::logger> logger_;
  Metrics metrics_;
  std::unique_ptr<AnalysisService> service_;
  std::unique_ptr<HttpServer> http_;
  int port_ = -1;
};

httplib::Result PostJson(httplib::Client& c, const std::string& path, const std::string& body,
                         httplib::Headers headers = {}) {
  return c.Post(path.c_str(), headers, body, "application/json");
}

json PollDone(httplib::Client& c, const std::string& location) {
  for (int i = 0; i < 600; ++i) {
    auto r = c.Get(location.c_str());
    EXPECT_TRUE(r);
    if (!r) return {};
    json op = json::parse(r->body);
    if (op["done"].get<bool>()) return op;
    std::this_thread::sleep_for(10ms);
  }
  ADD_FAILURE() << "operation never finished";
  return {};
}

void ExpectProblem(const httplib::Result& r, int status) {
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, status) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << r->body;
  const json p = json::parse(r->body, nullptr, false);
  ASSERT_FALSE(p.is_discarded()) << r->body;
  EXPECT_EQ(p.value("status", 0), status);
  EXPECT_TRUE(p.contains("type"));
  EXPECT_TRUE(p.contains("title"));
}

double Metric(httplib::Client& c, const std::string& series) {
  auto r = c.Get("/metrics");
  if (!r) return -1;
  std::size_t pos = r->body.find("\n" + series + " ");
  if (pos == std::string::npos) return 0;
  return std::stod(r->body.substr(pos + series.size() + 2));
}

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

TEST(Server, CancelStopsTheWorkerWithin100ms) {
  TestServer s;
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kSlowPartition);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202);
  const std::string location = r->get_header_value("Location");
  // Wait until it really runs.
  for (int i = 0; i < 300; ++i) {
    const json op = json::parse(c.Get(location.c_str())->body);
    if (op["metadata"]["state"] == "running" && op["metadata"]["progress"].get<double>() > 0) break;
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(100ms);
  auto op = s.service().GetOperation(location.substr(15));
  ASSERT_TRUE(op);
  ASSERT_FALSE(op->Snapshot().done());
  const auto t0 = std::chrono::steady_clock::now();
  auto cancel = c.Post((location + ":cancel").c_str());
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 200);
  while (s.service().BusyWorkers() > 0 && std::chrono::steady_clock::now() - t0 < 2s) std::this_thread::sleep_for(1ms);
  const auto stopped = std::chrono::steady_clock::now() - t0;
  EXPECT_LT(stopped, 100ms);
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
  TestServer s(config, SlowAnalysis(2000));
  auto c = s.Client();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=10"}});
  ExpectProblem(r, 504);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  const json op = PollDone(c, r->get_header_value("Location"));
  EXPECT_EQ(op["metadata"]["state"], "failed");
  EXPECT_EQ(op["error"]["status"], 504);
}

TEST(Server, QueueFullAnswers429WithRetryAfter) {
  ServerConfig config;
  config.workers = 1;
  config.queue_capacity = 1;
  TestServer s(config, SlowAnalysis(400));
  auto c = s.Client();
  auto a = PostJson(c, "/v1/analyses", Endpoints(10));
  ASSERT_EQ(a->status, 202);
  while (s.service().BusyWorkers() == 0) std::this_thread::sleep_for(1ms);  // a runs
  auto b = PostJson(c, "/v1/analyses", Endpoints(11));
  ASSERT_EQ(b->status, 202);  // b waits in the queue
  auto ready = c.Get("/readyz");
  EXPECT_EQ(ready->status, 503);
  auto full = PostJson(c, "/v1/analyses", Endpoints(12));
  ExpectProblem(full, 429);
  EXPECT_FALSE(full->get_header_value("Retry-After").empty());
  EXPECT_EQ(PollDone(c, b->get_header_value("Location"))["metadata"]["state"], "succeeded");
  EXPECT_EQ(c.Get("/readyz")->status, 200);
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
  EXPECT_GE(Metric(c, "pkbarrier_computations_total{kind=\"dispersal\",outcome=\"ok\"}"), 1.0);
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
  TestServer s({}, SlowAnalysis(300, &calls));
  auto c1 = s.Client();
  auto c2 = s.Client();
  std::optional<httplib::Result> r1, r2;
  std::thread t1([&] { r1.emplace(PostJson(c1, "/v1/analyses", kEndpoints, {{"Prefer", "wait=10"}})); });
  std::thread t2([&] { r2.emplace(PostJson(c2, "/v1/analyses", kEndpoints, {{"Prefer", "wait=10"}})); });
  t1.join();
  t2.join();
  ASSERT_TRUE(*r1 && *r2);
  EXPECT_EQ((*r1)->status, 200);
  EXPECT_EQ((*r2)->status, 200);
  EXPECT_EQ((*r1)->body, (*r2)->body);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(Metric(c1, "pkbarrier_computations_total{kind=\"endpoints\",outcome=\"ok\"}"), 1.0);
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

TEST(Server, BatchSweepOf12Items) {
  TestServer s;
  auto c = s.Client();
  json batch = {{"base", json::parse(kEndpoints)},
                {"sweep",
                 {{"/game/pursuer/speed_ft_s", {800, 850, 900}},
                  {"/game/evader/load_factor_max", {2.5, 4}},
                  {"/game/target/contour_semi_minor_ft", {1800, 2000}}}}};
  auto r = PostJson(c, "/v1/batches", batch.dump());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const json created = json::parse(r->body);
  EXPECT_EQ(created["items"].size(), 12u);
  const std::string location = r->get_header_value("Location");
  auto lines = c.Get((location + "/results").c_str());
  ASSERT_EQ(lines->status, 200);
  EXPECT_EQ(lines->get_header_value("Content-Type"), "application/x-ndjson");
  std::size_t n = 0, start = 0;
  std::set<double> speeds;
  while (start < lines->body.size()) {
    const std::size_t end = lines->body.find('\n', start);
    const json line = json::parse(lines->body.substr(start, end - start));
    EXPECT_EQ(line["index"], n);
    EXPECT_EQ(line["state"], "succeeded");
    speeds.insert(line["result"]["request"]["game"]["pursuer"]["speed_ft_s"].get<double>());
    ++n;
    start = end + 1;
  }
  EXPECT_EQ(n, 12u);
  EXPECT_EQ(speeds.size(), 3u);
  const json status = json::parse(c.Get(location.c_str())->body);
  EXPECT_TRUE(status["done"].get<bool>());
  EXPECT_EQ(status["state"], "succeeded");
  EXPECT_EQ(status["counts"]["succeeded"], 12);
  // A bad item names its index.
  json bad = {{"items", {json::parse(kEndpoints), json{{"kind", "nope"}}}}};
  auto rejected = PostJson(c, "/v1/batches", bad.dump());
  ExpectProblem(rejected, 400);
  EXPECT_EQ(json::parse(rejected->body)["errors"][0]["field"].get<std::string>().rfind("/items/1", 0), 0u);
  json too_many = {{"base", json::parse(kEndpoints)}, {"sweep", {{"/nu/count", json::array()}}}};
  for (int i = 0; i < 1001; ++i) too_many["sweep"]["/nu/count"].push_back(2 + i);
  ExpectProblem(PostJson(c, "/v1/batches", too_many.dump()), 400);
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

// Sends raw bytes and returns the whole answer (the server closes or times out).
std::string RawRequest(int port, const std::string& bytes) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return "";
  }
  timeval tv{2, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  (void)!write(fd, bytes.data(), bytes.size());
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(fd);
  return out;
}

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
  const std::string chunked = RawRequest(
      s.port(),
      "POST /v1/analyses HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
      "5\r\n{\"a\":\r\n0\r\n\r\n");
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
  // Request metrics are recorded after the response is written: poll briefly.
  auto m = c.Get("/metrics");
  for (int i = 0; i < 100 && m->body.find(R"(route="/v1/operations/{id}",method="GET",code="404")") == std::string::npos; ++i) {
    std::this_thread::sleep_for(10ms);
    m = c.Get("/metrics");
  }
  EXPECT_NE(m->body.find(R"(http_requests_total{route="/livez",method="GET",code="200"})"), std::string::npos);
  EXPECT_NE(m->body.find(R"(http_requests_total{route="/v1/operations/{id}",method="GET",code="404"})"),
            std::string::npos);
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
                           "/v1/operations/{id}/events", "/v1/results/{hash}", "/v1/batches", "/v1/batches/{id}",
                           "/v1/batches/{id}/results", "/livez", "/readyz", "/metrics", "/openapi.json"}) {
    EXPECT_TRUE(doc["paths"].contains(path)) << path;
  }
}
#endif

}  // namespace
}  // namespace pkbarrier::server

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
  const double hits_before = Metric(c, "pkbarrier_cache_hits");
  auto p = PostJson(c, "/v1/analyses", partition, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(p);
  ASSERT_EQ(p->status, 200);
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits"), hits_before + 1.0);  // the dispersal dependency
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
  double hits = Metric(c, "pkbarrier_cache_hits");
  const std::string vv_partition = R"({"kind":"partition","game":)" + vv_game + band;
  auto vp = PostJson(c, "/v1/analyses", vv_partition, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(vp);
  ASSERT_EQ(vp->status, 200) << vp->body.substr(0, 300);
  EXPECT_EQ(Metric(c, "pkbarrier_cache_hits"), hits);  // no dependency found: the CV dispersal is not its own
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
  hits = Metric(c, "pkbarrier_cache_hits");
  const std::string cv_partition = R"({"kind":"partition","game":)" + cv_game + band;
  auto cp = PostJson(c, "/v1/analyses", cv_partition, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(cp);
  ASSERT_EQ(cp->status, 200);
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits"), hits + 1.0);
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
  const double hits = Metric(c, "pkbarrier_cache_hits");
  auto sim = PostJson(c, "/v1/analyses", kSimulate, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(sim);
  ASSERT_EQ(sim->status, 200) << sim->body;
  EXPECT_EQ(json::parse(sim->body)["outcome"], "captured");
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits"), hits + 1.0);  // the value-function dependency
  const auto parsed = api::ParseAnalysisRequest(kSimulate, api::Limits{});
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(json::parse(sim->body), api::RunAnalysis(*parsed.value(), RunContext{}).document);
  // A capture_region of the same computation with other outputs renders from the cached
  // value function too, and so does a simulate after it (one value function per computation).
  const std::string other_outputs = R"({"kind":"capture_region",)" PKB_AIR3D_GAME "," PKB_AIR3D_COMPUTATION
                                    R"(,"slices":{"psi_deg":[0,90]},"probe":[[0,0,0]]})";
  const double hits_before_outputs = Metric(c, "pkbarrier_cache_hits");
  auto outputs = PostJson(c, "/v1/analyses", other_outputs, {{"Prefer", "wait=30"}});
  ASSERT_TRUE(outputs);
  ASSERT_EQ(outputs->status, 200) << outputs->body;
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits"), hits_before_outputs + 1.0);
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
  const double hits_before_sim2 = Metric(c, "pkbarrier_cache_hits");
  auto sim2 = PostJson(c, "/v1/analyses", R"({"kind":"simulate",)" PKB_AIR3D_GAME R"(,"capture_region":{)" + computation2 +
                                              R"(},"start":{"x_ft":9,"y_ft":0.5,"psi_rad":3.14159},"horizon_s":10})",
                       {{"Prefer", "wait=30"}});
  ASSERT_TRUE(sim2);
  ASSERT_EQ(sim2->status, 200) << sim2->body;
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits"), hits_before_sim2 + 1.0);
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
  const double hits = Metric(c, "pkbarrier_cache_hits");
  const std::string sim_body = R"({"kind":"simulate",)" + game_at + "800" + rest + R"(,"capture_region":{)" + computation +
                               R"(},"start":{"x_ft":-6000,"y_ft":800,"psi_rad":0.2},"horizon_s":2})";
  auto sim = PostJson(c, "/v1/analyses", sim_body, {{"Prefer", "wait=60"}});
  ASSERT_TRUE(sim);
  ASSERT_EQ(sim->status, 200) << sim->body;
  EXPECT_GE(Metric(c, "pkbarrier_cache_hits"), hits + 1.0);  // the 5-D value function, computed for 850 ft/s
  const auto parsed = api::ParseAnalysisRequest(sim_body, api::Limits{});
  ASSERT_TRUE(parsed.has_value());
  const json direct = api::RunAnalysis(*parsed.value(), RunContext{}).document;
  EXPECT_EQ(json::parse(sim->body), direct);
  EXPECT_EQ(direct["trajectory"]["speeds"]["pursuer_ft_s"][0], 800.0);
}

}  // namespace
}  // namespace pkbarrier::server
