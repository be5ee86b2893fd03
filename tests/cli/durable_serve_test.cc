// `pkbarrier serve --data-dir` as a process (issue 13): a restart — kill -9 or SIGTERM —
// keeps every accepted operation. Finished ones are served as before (same id, the same
// result document, the same ETag); one its client cancelled stays cancelled; queued and
// running ones are queued again and run to completion; numbering goes on. A data
// directory that cannot be used stops the start with exit code 5. Plain sockets
// (tests/support).
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/raw_http.h"
#include "support/serve_process.h"
#include "support/temp_dir.h"

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;
using namespace std::chrono_literals;

const char kDispersal[] =
    R"({"kind":"dispersal","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"pk":0.5555555555555556}}})";

// ≈ 1.4 s of numerics each on this machine kind; `count` makes each one a new request.
std::string SlowPartition(int count) {
  return R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
         R"("target":{"contour_semi_minor_ft":2000}},"search":{"nu_samples":2000,"dwell_samples":2000},)"
         R"("band":{"nu":{"min":-3,"max":0.4,"count":)" +
         std::to_string(count) + "}}}";
}

using TempDir = pkbarrier::testing::TempDir;  // tests/support/temp_dir.h

json Parse(const RawResponse& r) { return json::parse(r.body, nullptr, false); }

int StartServer(ServeProcess& server, const std::string& data_dir) {
  if (!server.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--grace-s", "0.2",
                     "--data-dir", data_dir})) {
    return -1;
  }
  const int port = server.WaitForPort(10s);
  for (const auto until = Clock::now() + 10s; port > 0 && Clock::now() < until; std::this_thread::sleep_for(20ms)) {
    if (HttpOnce(port, "GET", "/readyz").status == 200) return port;
  }
  return -1;
}

std::string OperationPath(const RawResponse& accepted) { return "/v1/" + Parse(accepted).value("name", ""); }

// The operation at `path` once done (long-polls), or its last state.
json WaitDone(int port, const std::string& path, Clock::duration timeout) {
  json op;
  for (const auto until = Clock::now() + timeout; Clock::now() < until;) {
    op = Parse(HttpOnce(port, "GET", path + "?wait=5s", "", "", 15s));
    if (op.is_object() && op.value("done", false)) return op;
  }
  return op;
}

void RestartKeepsEveryAcceptedOperation(int signal) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  std::string done_path, done_etag, cancelled_path;
  json done_result;
  std::vector<std::string> pending;  // accepted, not done at the signal
  std::vector<std::string> pending_create_times;
  {
    ServeProcess first(PKB_CLI_PATH);
    const int port = StartServer(first, dir.path());
    ASSERT_GT(port, 0) << first.Stderr();
    // A finished operation, its result read.
    const RawResponse done = HttpOnce(port, "POST", "/v1/analyses", kDispersal, "Prefer: wait=60\r\n", 70s);
    ASSERT_EQ(done.status, 200) << done.head << done.body;
    done_path = done.Header("Location");
    done_etag = done.Header("ETag");
    done_result = Parse(done);
    ASSERT_FALSE(done_etag.empty());
    // Three slow ones on one worker: one runs, two wait.
    for (int i = 0; i < 3; ++i) {
      const RawResponse accepted = HttpOnce(port, "POST", "/v1/analyses", SlowPartition(1990 + i));
      ASSERT_EQ(accepted.status, 202) << accepted.body;
      pending.push_back(OperationPath(accepted));
      pending_create_times.push_back(Parse(accepted)["metadata"].value("create_time", ""));
    }
    // One its client cancelled while it waited.
    const RawResponse cancel_me = HttpOnce(port, "POST", "/v1/analyses", SlowPartition(1980));
    ASSERT_EQ(cancel_me.status, 202);
    cancelled_path = OperationPath(cancel_me);
    ASSERT_EQ(HttpOnce(port, "POST", cancelled_path + ":cancel").status, 200);
    // Until the first slow one runs.
    std::string state;
    for (const auto until = Clock::now() + 10s; Clock::now() < until && state != "running";
         std::this_thread::sleep_for(5ms)) {
      state = Parse(HttpOnce(port, "GET", pending[0]))["metadata"].value("state", "");
    }
    ASSERT_EQ(state, "running") << "the first slow partition did not start";
    ASSERT_EQ(::kill(first.pid(), signal), 0);
    ASSERT_TRUE(first.Exited(15s)) << first.Stderr();
  }

  ServeProcess second(PKB_CLI_PATH);
  const int port = StartServer(second, dir.path());
  ASSERT_GT(port, 0) << second.Stderr();
  EXPECT_NE(second.Stderr().find(R"("computations_requeued":3)"), std::string::npos) << second.Stderr();

  // The finished operation: the same id, the same result document and ETag.
  const json done = Parse(HttpOnce(port, "GET", done_path));
  ASSERT_TRUE(done.is_object()) << done_path;
  EXPECT_EQ(done["metadata"]["state"], "succeeded");
  EXPECT_EQ(done["response"], done_result);
  const RawResponse result = HttpOnce(port, "GET", "/v1/results/" + done["metadata"].value("result_hash", ""));
  EXPECT_EQ(result.status, 200);
  EXPECT_EQ(result.Header("ETag"), done_etag);
  EXPECT_EQ(Parse(result), done_result);
  // Cancelled by its client: still cancelled.
  const json cancelled = Parse(HttpOnce(port, "GET", cancelled_path));
  EXPECT_EQ(cancelled["metadata"]["state"], "cancelled") << cancelled;
  // The running one and the queued ones: queued again, run to completion, same ids and
  // creation times.
  for (std::size_t i = 0; i < pending.size(); ++i) {
    const json op = WaitDone(port, pending[i], 60s);
    EXPECT_EQ(op["metadata"]["state"], "succeeded") << pending[i] << ": " << op;
    EXPECT_EQ(op["response"]["status"], "ok") << pending[i];
    EXPECT_EQ(op["metadata"]["create_time"], pending_create_times[i]) << pending[i];
  }
  // New work gets new ids: the numbering goes on after the stored operations.
  const RawResponse fresh = HttpOnce(port, "POST", "/v1/analyses", SlowPartition(1970));
  ASSERT_EQ(fresh.status, 202);
  EXPECT_NE(OperationPath(fresh), pending[0]);
  const json listing = Parse(HttpOnce(port, "GET", "/v1/operations?page_size=100"));
  EXPECT_EQ(listing["operations"].size(), 6u) << listing;
  ASSERT_EQ(::kill(second.pid(), SIGTERM), 0);
  EXPECT_TRUE(second.Exited(15s));
}

TEST(DurableServe, KillNineKeepsEveryAcceptedOperation) { RestartKeepsEveryAcceptedOperation(SIGKILL); }

// The intermediates outlive the process too: after a kill -9, a partition reuses the
// dispersal result the first process computed (a cache hit, read back from the store's
// intermediates table) and answers byte for byte what a process that computed everything
// itself answers. A blob that does not decode is logged and computed again (the same
// answer): tests/server/durable_store_test.cc.
TEST(DurableServe, APartitionAfterARestartReusesTheStoredDispersal) {
  TempDir dir;
  const std::string partition =
      R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
      R"("target":{"pk":0.5555555555555556}},"band":{"nu":[-0.5,0.0,0.2]}})";
  {
    ServeProcess first(PKB_CLI_PATH);
    const int port = StartServer(first, dir.path());
    ASSERT_GT(port, 0) << first.Stderr();
    ASSERT_EQ(HttpOnce(port, "POST", "/v1/analyses", kDispersal, "Prefer: wait=60\r\n", 70s).status, 200);
    ASSERT_EQ(::kill(first.pid(), SIGKILL), 0);
    ASSERT_TRUE(first.Exited(15s));
  }
  ServeProcess second(PKB_CLI_PATH);
  const int port = StartServer(second, dir.path());
  ASSERT_GT(port, 0) << second.Stderr();
  const double hits = Metric(port, "pkbarrier_cache_hits_total");
  ASSERT_GE(hits, 0.0);
  const RawResponse reused = HttpOnce(port, "POST", "/v1/analyses", partition, "Prefer: wait=60\r\n", 70s);
  ASSERT_EQ(reused.status, 200) << reused.body;
  EXPECT_GE(Metric(port, "pkbarrier_cache_hits_total"), hits + 1.0) << second.Stderr();
  EXPECT_NE(second.Stderr().find(R"("event":"dependency_reused")"), std::string::npos) << second.Stderr();
  EXPECT_NE(second.Stderr().find(R"("slot":"dispersal")"), std::string::npos) << second.Stderr();
  EXPECT_EQ(second.Stderr().find("intermediate_unreadable"), std::string::npos) << second.Stderr();
  ServeProcess local(PKB_CLI_PATH);
  const int local_port = StartServer(local, "");
  ASSERT_GT(local_port, 0) << local.Stderr();
  const RawResponse computed = HttpOnce(local_port, "POST", "/v1/analyses", partition, "Prefer: wait=60\r\n", 70s);
  ASSERT_EQ(computed.status, 200);
  EXPECT_EQ(reused.body, computed.body);
  EXPECT_EQ(reused.Header("ETag"), computed.Header("ETag"));
}

// SIGTERM with a grace period shorter than the running operation: the service stops it,
// but the store keeps it (and the queued ones) for the next start.
TEST(DurableServe, SigtermKeepsTheOperationsItStopped) { RestartKeepsEveryAcceptedOperation(SIGTERM); }

// A result the store cannot take (here: larger than its bound, --data-max-mb 1) is kept in
// memory and served, and the service says it cannot keep more: 503 store-unavailable with
// Retry-After for new work and for /readyz, instead of accepting what it may lose.
TEST(DurableServe, AStoreThatCannotTakeAResultRefusesNewWorkWith503) {
  TempDir dir;
  ServeProcess server(PKB_CLI_PATH);
  ASSERT_TRUE(server.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--data-dir", dir.path(),
                            "--data-max-mb", "1"}));
  const int port = server.WaitForPort(10s);
  ASSERT_GT(port, 0) << server.Stderr();
  // Two trajectories sampled every 10 ms for 60 s: about 2 MB of result.
  const std::string big =
      R"({"kind":"trajectories","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
      R"("target":{"pk":0.5555555555555556}},"nu":[-0.05,-0.5],)"
      R"("integration":{"horizon_s":60,"sample_spacing_s":0.01}})";
  RawResponse answered;
  for (const auto until = Clock::now() + 10s; Clock::now() < until; std::this_thread::sleep_for(50ms)) {
    answered = HttpOnce(port, "POST", "/v1/analyses", big, "Prefer: wait=60\r\n", 70s);
    if (answered.status != 503) break;  // readiness races the first start-up moments
  }
  ASSERT_EQ(answered.status, 200) << answered.body.substr(0, 300);
  EXPECT_GT(answered.body.size(), 1000000u);
  const RawResponse refused = HttpOnce(port, "POST", "/v1/analyses", kDispersal);
  EXPECT_EQ(refused.status, 503) << refused.body;
  EXPECT_EQ(Parse(refused).value("type", ""), "https://pkbarrier.dev/problems/store-unavailable") << refused.body;
  EXPECT_EQ(refused.Header("Retry-After"), "5");
  EXPECT_EQ(HttpOnce(port, "GET", "/readyz").status, 503);
  // The result it could not store durably is still served.
  const RawResponse again = HttpOnce(port, "GET", answered.Header("Location"));
  EXPECT_EQ(Parse(again)["metadata"]["state"], "succeeded");
  EXPECT_TRUE(Parse(again).contains("response"));
  EXPECT_NE(server.Stderr().find(R"("event":"store_write_failed")"), std::string::npos);
}

int ExitCodeOfServe(const std::string& data_dir, std::string* err) {
  ServeProcess server(PKB_CLI_PATH);
  EXPECT_TRUE(server.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--data-dir", data_dir}));
  if (!server.Exited(10s)) {
    *err = server.Stderr();
    return -1;
  }
  *err = server.Stderr();
  return WIFEXITED(server.status()) ? WEXITSTATUS(server.status()) : -2;
}

TEST(DurableServe, ADataDirectoryThatCannotBeUsedIsExitCodeFive) {
  TempDir dir;
  std::string err;
  // Under a regular file: the directory cannot be created.
  const std::string file = dir.path() + "/a-file";
  std::ofstream(file) << "x";
  EXPECT_EQ(ExitCodeOfServe(file + "/data", &err), 5) << err;
  EXPECT_NE(err.find("cannot use the data directory"), std::string::npos) << err;
  // A database file that is not one.
  const std::string not_db = dir.path() + "/not-a-db";
  std::filesystem::create_directories(not_db);
  std::ofstream(not_db + "/pkbarrier.db") << std::string(8192, 'z');
  EXPECT_EQ(ExitCodeOfServe(not_db, &err), 5) << err;
  EXPECT_NE(err.find("pkbarrier.db"), std::string::npos) << err;
}

}  // namespace
}  // namespace pkbarrier::testing
