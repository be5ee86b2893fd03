// The distributed store (issue 13, `--store redis://…`) with real processes: a
// redis-server on a free loopback port, started and stopped by the test; two API nodes
// (`pkbarrier serve --workers 0 --store …`) and three workers (`pkbarrier worker --store
// …`). A batch submitted to API A is polled through API B and streamed (SSE) through A;
// a worker killed with SIGKILL in the middle of a level-set job loses it to another worker,
// which finishes it, and no job is run to its end twice; a cancel sent to B stops the
// worker running A's job; killing API A loses nothing (B serves every operation); a Redis
// stopped for 5 s makes the API answer 503 with Retry-After, and everything accepted is
// there when it is back. Every kind's result document is byte for byte the in-process one.
// Without redis-server installed the tests skip, saying so (tools/install_deps.sh installs
// it, so CI never skips).
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/raw_http.h"
#include "support/redis_process.h"
#include "support/serve_process.h"

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;
using namespace std::chrono_literals;

json Parse(const RawResponse& r) { return json::parse(r.body, nullptr, false); }

// Waits until `port` answers /readyz with 200.
bool WaitReady(int port, Clock::duration timeout) {
  for (const auto until = Clock::now() + timeout; Clock::now() < until; std::this_thread::sleep_for(50ms)) {
    if (HttpOnce(port, "GET", "/readyz", "", "", 2s).status == 200) return true;
  }
  return false;
}

int StartApi(ServeProcess& api, const std::string& store) {
  if (!api.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "0", "--store", store})) return -1;
  const int port = api.WaitForPort(10s);
  return port > 0 && WaitReady(port, 10s) ? port : -1;
}

int StartWorker(ServeProcess& worker, const std::string& store) {
  if (!worker.Start({"worker", "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--lease-s", "2",
                     "--store", store})) {
    return -1;
  }
  const int port = worker.WaitForPort(10s);
  return port > 0 && WaitReady(port, 10s) ? port : -1;
}

// The operation at `path` ("/v1/operations/ID") on `port` once done (long-polls), or its
// last answer.
json WaitDone(int port, const std::string& path, Clock::duration timeout) {
  json op;
  for (const auto until = Clock::now() + timeout; Clock::now() < until;) {
    const RawResponse r = HttpOnce(port, "GET", path + "?wait=5s", "", "", 15s);
    op = Parse(r);
    if (r.status == 200 && op.is_object() && op.value("done", false)) return op;
    if (r.status != 200) std::this_thread::sleep_for(100ms);
  }
  return op;
}

// The operation's state on `port` becomes `state` (polled), or its last state.
std::string WaitState(int port, const std::string& path, const std::string& state, Clock::duration timeout) {
  std::string seen;
  for (const auto until = Clock::now() + timeout; Clock::now() < until; std::this_thread::sleep_for(20ms)) {
    const json op = Parse(HttpOnce(port, "GET", path));
    seen = op.is_object() && op.contains("metadata") ? op["metadata"].value("state", "") : "";
    if (seen == state) break;
  }
  return seen;
}

// The JSON log events `event` of a process's log, as {"computation" → count}.
std::map<std::string, int> EventsByComputation(const std::string& log, const std::string& event) {
  std::map<std::string, int> out;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("log") || !j["log"].is_object()) continue;
    const json& e = j["log"];
    if (e.value("event", "") != event) continue;
    const std::string id = e.contains("computation") ? e.value("computation", "") : e.value("operation", "");
    ++out[id];
  }
  return out;
}

// The state of the job_finished event of computation `id` in a worker's log ("" if none).
std::string FinishedState(const std::string& log, const std::string& id) {
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("log") || !j["log"].is_object()) continue;
    const json& e = j["log"];
    if (e.value("event", "") == "job_finished" && e.value("computation", "") == id) return e.value("state", "");
  }
  return "";
}

// The level-set kinds on the coarse air3D grid of tests/server/test_server.h.
std::string Air3dGame() {
  return R"("game":{"pursuer":{"speed_ft_s":5,"turn_rate_rad_s":1},"evader":{"speed_ft_s":5,"turn_rate_rad_s":1},)"
         R"("target":{"type":"circle","radius_ft":5}})";
}
std::string CoarseRegion(double horizon_s) {
  return R"("grid":{"x_ft":{"min":-6,"max":20,"nodes":27},"y_ft":{"min":-10,"max":10,"nodes":21},"psi_nodes":24},)"
         R"("horizon_s":)" +
         json(horizon_s).dump();
}
// A level-set job of several seconds on one worker (a fine grid, no convergence stop);
// `horizon_s` makes each one a new request.
std::string SlowCaptureRegion(double horizon_s) {
  return R"({"kind":"capture_region",)" + Air3dGame() +
         R"(,"grid":{"x_ft":{"min":-6,"max":20,"nodes":61},"y_ft":{"min":-10,"max":10,"nodes":50},"psi_nodes":60},)"
         R"("horizon_s":)" +
         json(horizon_s).dump() + R"(,"convergence":{"criterion":"none"}})";
}

const char kCvGame[] =
    R"("game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},"target":{"pk":0.5555555555555556}})";

// 30 analyses, five of each kind, all different, and none of them a dependency of another:
// a simulate caches its capture region under that region's own hash (CacheIntermediate), so
// a capture_region item equal to it would be served from the cache at submission, with no
// operation, whenever a worker finished the simulate before the batch reached that item.
// The simulates' region (horizon 3.0 s) is therefore none of the capture_region items'
// (2.0–2.8 s), and every item becomes one job.
std::vector<json> ThirtyAnalyses() {
  std::vector<json> out;
  for (int i = 0; i < 5; ++i) {
    out.push_back(json::parse(R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":)" + std::to_string(800 + 10 * i) +
                              R"(},"evader":{"speed_ft_s":780},"target":{"contour_semi_minor_ft":2000}},)"
                              R"("nu":{"min":-1,"max":0.4,"count":15}})"));
    out.push_back(json::parse(R"({"kind":"trajectories",)" + std::string(kCvGame) +
                              R"(,"end_points":[{"nu":)" + json(-0.05 * (i + 1)).dump() +
                              R"(,"half_plane":"upper","branch":0}],"stop":{"q_crossing":1},)"
                              R"("integration":{"horizon_s":30,"sample_spacing_s":0.5}})"));
    out.push_back(json::parse(R"({"kind":"dispersal","game":{"pursuer":{"speed_ft_s":)" + std::to_string(850 + 5 * i) +
                              R"(},"evader":{"speed_ft_s":780},"target":{"pk":0.5555555555555556}}})"));
    out.push_back(json::parse(R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
                              R"("target":{"contour_semi_minor_ft":)" +
                              std::to_string(1900 + 50 * i) + "}}}"));
    out.push_back(json::parse(R"({"kind":"capture_region",)" + Air3dGame() + "," + CoarseRegion(2.0 + 0.2 * i) + "}"));
    out.push_back(json::parse(R"({"kind":"simulate",)" + Air3dGame() + R"(,"capture_region":{)" + CoarseRegion(3.0) +
                              R"(},"start":{"x_ft":)" + std::to_string(8 + i) +
                              R"(,"y_ft":0.5,"psi_rad":3.14159},"horizon_s":10})"));
  }
  return out;
}

// Submits `request` to `port` (202 expected); returns "/v1/operations/ID", or "" (failed).
std::string Submit(int port, const std::string& request) {
  const RawResponse r = HttpOnce(port, "POST", "/v1/analyses", request, "Prefer: respond-async\r\n");
  const json j = Parse(r);
  if (r.status != 202 || !j.is_object()) return "";
  return "/v1/" + j.value("name", "");
}

struct Cluster {
  RedisProcess redis;
  ServeProcess api_a{PKB_CLI_PATH}, api_b{PKB_CLI_PATH};
  std::vector<std::unique_ptr<ServeProcess>> workers;
  int port_a = -1, port_b = -1;
  std::vector<int> worker_ports;

  bool Start(int worker_count) {
    if (!redis.Start()) return false;
    port_a = StartApi(api_a, redis.Url());
    port_b = StartApi(api_b, redis.Url());
    for (int i = 0; i < worker_count; ++i) {
      workers.push_back(std::make_unique<ServeProcess>(PKB_CLI_PATH));
      worker_ports.push_back(StartWorker(*workers.back(), redis.Url()));
      if (worker_ports.back() < 0) return false;
    }
    return port_a > 0 && port_b > 0;
  }
};

TEST(ClusterServe, TwoApisAndThreeWorkersShareOneRedisAndLoseNothing) {
  PKB_SKIP_WITHOUT_REDIS();
  Cluster c;
  ASSERT_TRUE(c.Start(3)) << c.redis.Log() << c.api_a.Stderr();

  // A batch of 30 to API A.
  const std::vector<json> analyses = ThirtyAnalyses();
  const RawResponse created = HttpOnce(c.port_a, "POST", "/v1/batches", json{{"items", analyses}}.dump());
  ASSERT_EQ(created.status, 202) << created.body;
  const json batch = Parse(created);
  ASSERT_EQ(batch["items"].size(), 30u);
  std::vector<std::string> paths;
  for (const json& item : batch["items"]) {
    ASSERT_TRUE(item.contains("operation")) << "an item served from the cache at submission: " << item.dump();
    paths.push_back("/v1/" + item.value("operation", ""));
  }

  // One of them streamed through A while all are polled through B.
  std::string stream;
  std::thread sse([&] { stream = HttpOnce(c.port_a, "GET", paths[3] + "/events", "", "", 120s).body; });
  std::vector<json> done;
  for (const std::string& path : paths) done.push_back(WaitDone(c.port_b, path, 120s));
  sse.join();
  for (std::size_t i = 0; i < done.size(); ++i) {
    ASSERT_TRUE(done[i].value("done", false)) << paths[i] << " " << done[i].dump();
    EXPECT_EQ(done[i]["metadata"]["state"], "succeeded") << done[i].dump();
  }
  EXPECT_NE(stream.find("event: done"), std::string::npos) << stream;
  EXPECT_NE(stream.find("\"state\":\"succeeded\""), std::string::npos) << stream;
  // The batch itself through B (it was created on A).
  const json batch_b = Parse(HttpOnce(c.port_b, "GET", "/v1/" + batch.value("name", "")));
  ASSERT_TRUE(batch_b.is_object()) << batch_b.dump();
  ASSERT_EQ(batch_b["items"].size(), 30u) << batch_b.dump().substr(0, 600);
  for (const json& item : batch_b["items"]) EXPECT_EQ(item["state"], "succeeded") << item.dump();
  // Every job ran on a worker, and the three shared them.
  int finished = 0;
  for (int port : c.worker_ports) finished += static_cast<int>(Metric(port, "pkbarrier_jobs_finished_total"));
  EXPECT_EQ(finished, 30);

  // Same answers: each kind's document from the Redis path (through B) is byte for byte
  // the in-process one's.
  {
    ServeProcess local(PKB_CLI_PATH);
    ASSERT_TRUE(local.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "2", "--data-dir", ""}));
    const int port = local.WaitForPort(10s);
    ASSERT_GT(port, 0);
    for (std::size_t i = 0; i < 6; ++i) {  // one of each kind
      const std::string hash = done[i]["metadata"].value("result_hash", "");
      const json here = WaitDone(port, Submit(port, analyses[i].dump()), 60s);
      ASSERT_EQ(here["metadata"].value("result_hash", ""), hash) << analyses[i].dump();
      const RawResponse in_process = HttpOnce(port, "GET", "/v1/results/" + hash);
      const RawResponse via_redis = HttpOnce(c.port_b, "GET", "/v1/results/" + hash);
      ASSERT_EQ(in_process.status, 200);
      ASSERT_EQ(via_redis.status, 200);
      EXPECT_EQ(via_redis.body, in_process.body) << analyses[i].value("kind", "");
      EXPECT_EQ(via_redis.Header("ETag"), in_process.Header("ETag"));
    }
  }

  // SIGKILL the worker running a level-set job: another one takes it over and finishes it.
  const std::string slow = Submit(c.port_a, SlowCaptureRegion(6.0));
  ASSERT_FALSE(slow.empty());
  const std::string slow_id = slow.substr(slow.rfind('/') + 1);
  // The same request through B joins A's computation (single flight across processes).
  const std::string joined = Submit(c.port_b, SlowCaptureRegion(6.0));
  ASSERT_FALSE(joined.empty());
  EXPECT_NE(c.api_b.Stderr().find(R"("computation":")" + slow_id + R"(","event":"operation_joined")"),
            std::string::npos)
      << c.api_b.Stderr().substr(0, 2000);
  ASSERT_EQ(WaitState(c.port_b, slow, "running", 30s), "running");
  int victim = -1;
  for (const auto until = Clock::now() + 10s; victim < 0 && Clock::now() < until; std::this_thread::sleep_for(20ms)) {
    for (std::size_t w = 0; w < c.workers.size(); ++w) {
      if (EventsByComputation(c.workers[w]->Stderr(), "operation_started").count(slow_id)) victim = static_cast<int>(w);
    }
  }
  ASSERT_GE(victim, 0);
  ASSERT_TRUE(c.workers[victim]->Signal(SIGKILL));
  ASSERT_TRUE(c.workers[victim]->Exited(5s));
  const json reclaimed = WaitDone(c.port_b, slow, 120s);
  EXPECT_EQ(reclaimed["metadata"]["state"], "succeeded") << reclaimed.dump();
  const json joined_done = WaitDone(c.port_a, joined, 30s);  // B's operation, read through A
  EXPECT_EQ(joined_done["metadata"]["state"], "succeeded") << joined_done.dump();
  EXPECT_EQ(joined_done["metadata"]["result_hash"], reclaimed["metadata"]["result_hash"]);
  int takeovers = 0, ends = 0, twice = 0;
  for (const auto& w : c.workers) {
    takeovers += EventsByComputation(w->Stderr(), "job_reclaimed")[slow_id];
    ends += EventsByComputation(w->Stderr(), "job_finished")[slow_id];
    twice += static_cast<int>(EventsByComputation(w->Stderr(), "job_finished_twice").size());
  }
  EXPECT_EQ(takeovers, 1);
  EXPECT_EQ(ends, 1);
  EXPECT_EQ(twice, 0);
  for (std::size_t w = 0; w < c.workers.size(); ++w) {
    if (static_cast<int>(w) == victim) continue;
    EXPECT_EQ(Metric(c.worker_ports[w], "pkbarrier_jobs_finished_twice_total"), 0.0);
  }

  // A cancel sent to B stops the worker that runs A's job.
  const std::string doomed = Submit(c.port_a, SlowCaptureRegion(7.0));
  ASSERT_FALSE(doomed.empty());
  const std::string doomed_id = doomed.substr(doomed.rfind('/') + 1);
  ASSERT_EQ(WaitState(c.port_a, doomed, "running", 30s), "running");
  const auto cancelled_at = Clock::now();
  const RawResponse cancel = HttpOnce(c.port_b, "POST", doomed + ":cancel");
  ASSERT_EQ(cancel.status, 200) << cancel.body;
  const json after = WaitDone(c.port_a, doomed, 60s);
  EXPECT_EQ(after["metadata"]["state"], "cancelled") << after.dump();
  bool stopped = false;
  for (const auto until = Clock::now() + 30s; !stopped && Clock::now() < until; std::this_thread::sleep_for(50ms)) {
    for (const auto& w : c.workers) {
      const std::string log = w->Stderr();
      stopped = stopped || (EventsByComputation(log, "job_cancel_received").count(doomed_id) == 1 &&
                            FinishedState(log, doomed_id) == "cancelled");
    }
  }
  EXPECT_TRUE(stopped) << "the worker running " << doomed_id << " did not stop on the cancel";
  EXPECT_LT(Clock::now() - cancelled_at, 60s);

  // Killing API A loses nothing: B serves every operation, A's included.
  ASSERT_TRUE(c.api_a.Signal(SIGKILL));
  ASSERT_TRUE(c.api_a.Exited(5s));
  paths.push_back(slow);
  paths.push_back(joined);
  paths.push_back(doomed);
  for (const std::string& path : paths) {
    const RawResponse r = HttpOnce(c.port_b, "GET", path);
    ASSERT_EQ(r.status, 200) << path << " " << r.body;
    EXPECT_TRUE(Parse(r).value("done", false)) << r.body;
  }
  const RawResponse listed = HttpOnce(c.port_b, "GET", "/v1/operations?page_size=100");
  ASSERT_EQ(listed.status, 200);
  EXPECT_GE(Parse(listed)["operations"].size(), 33u) << listed.body.substr(0, 300);
}

// Intermediates shared (pkb:intermediate:{hash}): a partition that runs on a worker that
// never computed its dispersal result reuses the one another worker computed — a cache hit
// on that worker, no intermediate refused — and its document is byte for byte that of a
// process that computed everything itself.
TEST(ClusterServe, APartitionOnAFreshWorkerReusesTheDispersalAnotherOneComputed) {
  PKB_SKIP_WITHOUT_REDIS();
  Cluster c;
  ASSERT_TRUE(c.Start(1)) << c.redis.Log() << c.api_a.Stderr();
  const std::string dispersal = R"({"kind":"dispersal",)" + std::string(kCvGame) + "}";
  const std::string partition = R"({"kind":"partition",)" + std::string(kCvGame) + R"(,"band":{"nu":[-0.5,0.0,0.2]}})";
  const json computed = WaitDone(c.port_a, Submit(c.port_a, dispersal), 60s);
  ASSERT_EQ(computed["metadata"]["state"], "succeeded") << computed.dump();
  // The worker that computed it goes; a fresh one, with nothing in its memory, comes.
  ASSERT_TRUE(c.workers[0]->Signal(SIGTERM));
  ASSERT_TRUE(c.workers[0]->Exited(15s));
  ServeProcess fresh(PKB_CLI_PATH);
  const int fresh_port = StartWorker(fresh, c.redis.Url());
  ASSERT_GT(fresh_port, 0) << fresh.Stderr();
  const double hits = Metric(fresh_port, "pkbarrier_cache_hits_total");
  ASSERT_GE(hits, 0.0);
  const json done = WaitDone(c.port_b, Submit(c.port_b, partition), 60s);
  ASSERT_EQ(done["metadata"]["state"], "succeeded") << done.dump();
  EXPECT_GE(Metric(fresh_port, "pkbarrier_cache_hits_total"), hits + 1.0) << fresh.Stderr();
  EXPECT_NE(fresh.Stderr().find(R"("event":"dependency_reused")"), std::string::npos) << fresh.Stderr();
  EXPECT_NE(fresh.Stderr().find(R"("slot":"dispersal")"), std::string::npos) << fresh.Stderr();
  EXPECT_EQ(fresh.Stderr().find("intermediate_unreadable"), std::string::npos) << fresh.Stderr();
  ServeProcess local(PKB_CLI_PATH);
  ASSERT_TRUE(local.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--data-dir", ""}));
  const int port = local.WaitForPort(10s);
  ASSERT_GT(port, 0);
  const json here = WaitDone(port, Submit(port, partition), 60s);
  ASSERT_EQ(here["metadata"]["result_hash"], done["metadata"]["result_hash"]);
  const std::string result = "/v1/results/" + done["metadata"].value("result_hash", "");
  EXPECT_EQ(HttpOnce(c.port_a, "GET", result).body, HttpOnce(port, "GET", result).body);
}

// A sweep's swept values live with the batch in Redis: its summary through the other API
// node has them, and each ok item's figures.
TEST(ClusterServe, ABatchSummaryThroughTheOtherApiHasTheSweptValues) {
  PKB_SKIP_WITHOUT_REDIS();
  Cluster c;
  ASSERT_TRUE(c.Start(1)) << c.redis.Log() << c.api_a.Stderr();
  const json base = json::parse(R"({"kind":"dispersal",)" + std::string(kCvGame) + "}");
  const json body = {{"base", base}, {"sweep", {{"/game/pursuer/speed_ft_s", {{"from", 825}, {"to", 850}, {"step", 25}}}}}};
  const RawResponse created = HttpOnce(c.port_a, "POST", "/v1/batches", body.dump());
  ASSERT_EQ(created.status, 202) << created.body;
  const json batch = Parse(created);
  ASSERT_EQ(batch["items"].size(), 2u);
  for (const json& item : batch["items"]) {
    ASSERT_EQ(WaitDone(c.port_b, "/v1/" + item.value("operation", ""), 60s)["metadata"]["state"], "succeeded");
  }
  const RawResponse got = HttpOnce(c.port_b, "GET", "/v1/" + batch.value("name", "") + "/summary");
  ASSERT_EQ(got.status, 200) << got.body;
  const json summary = Parse(got);
  EXPECT_EQ(summary["pointers"], json({"/game/pursuer/speed_ft_s"}));
  ASSERT_EQ(summary["rows"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const json& row = summary["rows"][i];
    EXPECT_EQ(row["params"]["/game/pursuer/speed_ft_s"], 825 + 25 * static_cast<int>(i)) << row.dump();
    ASSERT_EQ(row["status"], "ok") << row.dump();
    const json doc = Parse(HttpOnce(c.port_b, "GET", "/v1/results/" + row.value("result_hash", "")));
    EXPECT_EQ(row["summary"]["x_ds_p_ft"], doc["x_ds"]["p_ft"]);
  }
  // With Redis stopped, API A (which holds the batch but never read its results, computed by
  // the worker) cannot read the figures: 503 store-unavailable, not rows of missing values.
  c.redis.Stop();
  const RawResponse outage = HttpOnce(c.port_a, "GET", "/v1/" + batch.value("name", "") + "/summary");
  EXPECT_EQ(outage.status, 503) << outage.body;
  EXPECT_EQ(Parse(outage).value("type", ""), "https://pkbarrier.dev/problems/store-unavailable") << outage.body;
}

TEST(ClusterServe, ARedisStoppedFor5sAnswers503ThenRecoversWithNothingLost) {
  PKB_SKIP_WITHOUT_REDIS();
  Cluster c;
  ASSERT_TRUE(c.Start(1)) << c.redis.Log();
  const std::string before = Submit(c.port_a, SlowCaptureRegion(3.0));
  ASSERT_FALSE(before.empty());
  ASSERT_EQ(WaitState(c.port_b, before, "running", 30s), "running");

  c.redis.Stop();
  const auto stopped_at = Clock::now();
  // New work and unknown reads answer 503 with Retry-After; readiness says 503.
  RawResponse refused;
  for (const auto until = Clock::now() + 4s; Clock::now() < until; std::this_thread::sleep_for(100ms)) {
    refused = HttpOnce(c.port_b, "POST", "/v1/analyses", ThirtyAnalyses()[0].dump(), "Prefer: respond-async\r\n");
    if (refused.status == 503) break;
  }
  EXPECT_EQ(refused.status, 503) << refused.body;
  EXPECT_EQ(Parse(refused).value("type", ""), "https://pkbarrier.dev/problems/store-unavailable") << refused.body;
  EXPECT_FALSE(refused.Header("Retry-After").empty());
  EXPECT_EQ(HttpOnce(c.port_b, "GET", "/readyz").status, 503);
  EXPECT_EQ(HttpOnce(c.port_a, "GET", "/v1/operations/0000000000000000000000000000").status, 503);
  EXPECT_EQ(HttpOnce(c.worker_ports[0], "GET", "/readyz").status, 503);
  std::this_thread::sleep_for(5s - (Clock::now() - stopped_at));

  ASSERT_TRUE(c.redis.Start());
  EXPECT_TRUE(WaitReady(c.port_a, 20s));
  EXPECT_TRUE(WaitReady(c.port_b, 20s));
  EXPECT_TRUE(WaitReady(c.worker_ports[0], 20s));
  // The job that ran through the outage ends, and its result is there; new work runs.
  const json ended = WaitDone(c.port_b, before, 120s);
  EXPECT_EQ(ended["metadata"]["state"], "succeeded") << ended.dump();
  const std::string hash = ended["metadata"].value("result_hash", "");
  EXPECT_EQ(HttpOnce(c.port_a, "GET", "/v1/results/" + hash).status, 200);
  const std::string after = Submit(c.port_b, ThirtyAnalyses()[0].dump());
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(WaitDone(c.port_a, after, 60s)["metadata"]["state"], "succeeded");
}

TEST(ClusterServe, StartupSaysWhenRedisCannotBeReachedOrRefusesThePassword) {
  PKB_SKIP_WITHOUT_REDIS();
  // Nobody listens there: exit code 6, the address on stderr.
  ServeProcess unreachable(PKB_CLI_PATH);
  const int free_port = FreeLoopbackPort();
  ASSERT_TRUE(unreachable.Start({"serve", "--port", "0", "--store", "redis://127.0.0.1:" + std::to_string(free_port)}));
  ASSERT_TRUE(unreachable.Exited(10s));
  EXPECT_EQ(WEXITSTATUS(unreachable.status()), 6) << unreachable.Stderr();
  EXPECT_NE(unreachable.Stderr().find("127.0.0.1:" + std::to_string(free_port)), std::string::npos);

  // A Redis with a password, given the wrong one: exit code 7, and no password in the output.
  RedisProcess redis({"--requirepass", "right-password-123", "--user", "pkb", "on", ">acl-secret-789", "~pkb:*", "&*", "+@all"});
  ASSERT_TRUE(redis.Start());
  ServeProcess wrong(PKB_CLI_PATH);
  ASSERT_TRUE(wrong.Start({"worker", "--port", "0", "--store",
                           "redis://default:wrong-password-456@127.0.0.1:" + std::to_string(redis.port())}));
  ASSERT_TRUE(wrong.Exited(10s));
  EXPECT_EQ(WEXITSTATUS(wrong.status()), 7) << wrong.Stderr();
  EXPECT_NE(wrong.Stderr().find("authentication failed"), std::string::npos) << wrong.Stderr();
  EXPECT_EQ(wrong.Stderr().find("wrong-password-456"), std::string::npos) << wrong.Stderr();

  // The right one: a worker serves its probes and metrics, and nothing else.
  ServeProcess right(PKB_CLI_PATH);
  ASSERT_TRUE(right.Start({"worker", "--port", "0", "--workers", "1", "--store",
                           "redis://:right-password-123@127.0.0.1:" + std::to_string(redis.port())}));
  const int port = right.WaitForPort(10s);
  ASSERT_GT(port, 0) << right.Stderr();
  EXPECT_TRUE(WaitReady(port, 10s));
  EXPECT_EQ(HttpOnce(port, "GET", "/livez").status, 200);
  EXPECT_GE(Metric(port, "pkbarrier_jobs_finished_total"), 0.0);
  EXPECT_EQ(HttpOnce(port, "POST", "/v1/analyses", ThirtyAnalyses()[0].dump()).status, 404);
  EXPECT_EQ(right.Stderr().find("right-password-123"), std::string::npos);

  // An ACL user (redis://USER:PASSWORD@…): its right password serves, a wrong one exits 7.
  ServeProcess acl(PKB_CLI_PATH);
  ASSERT_TRUE(acl.Start({"serve", "--port", "0", "--store",
                         "redis://pkb:acl-secret-789@127.0.0.1:" + std::to_string(redis.port())}));
  const int acl_port = acl.WaitForPort(10s);
  ASSERT_GT(acl_port, 0) << acl.Stderr();
  EXPECT_TRUE(WaitReady(acl_port, 10s));
  EXPECT_EQ(acl.Stderr().find("acl-secret-789"), std::string::npos);
  ServeProcess acl_wrong(PKB_CLI_PATH);
  ASSERT_TRUE(acl_wrong.Start({"serve", "--port", "0", "--store",
                               "redis://pkb:not-it@127.0.0.1:" + std::to_string(redis.port())}));
  ASSERT_TRUE(acl_wrong.Exited(10s));
  EXPECT_EQ(WEXITSTATUS(acl_wrong.status()), 7) << acl_wrong.Stderr();

  // A worker needs a store.
  ServeProcess storeless(PKB_CLI_PATH);
  ASSERT_TRUE(storeless.Start({"worker", "--port", "0"}));
  ASSERT_TRUE(storeless.Exited(10s));
  EXPECT_EQ(WEXITSTATUS(storeless.status()), 2);
  EXPECT_NE(storeless.Stderr().find("--store"), std::string::npos);
}

}  // namespace
}  // namespace pkbarrier::testing
