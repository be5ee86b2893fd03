// `pkbarrier serve` as a process: started on port 0 (the bound port read back from its
// "starting" log line), it answers /readyz, accepts a slow analysis, and on SIGTERM with
// that operation in flight drains and exits 0 within the grace period, logging the signal
// and its stop. Plain sockets (tests/support): no HTTP client library.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "support/raw_http.h"
#include "support/serve_process.h"

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// Starts `pkbarrier serve --grace-s grace_s`, submits `request` (202), waits until it runs,
// sends SIGTERM and expects exit status 0 within the grace period + 3 s, with the signal
// and the stop logged.
void SigtermWithOperationInFlight(const std::string& request, double grace_s) {
  ServeProcess server(PKB_CLI_PATH);
  std::ostringstream grace;
  grace << grace_s;
  ASSERT_TRUE(server.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--grace-s", grace.str()}));
  const int port = server.WaitForPort(5s);
  ASSERT_GT(port, 0) << server.Stderr();

  RawResponse ready;
  for (const auto until = Clock::now() + 5s; Clock::now() < until; std::this_thread::sleep_for(20ms)) {
    ready = HttpOnce(port, "GET", "/readyz");
    if (ready.status == 200) break;
  }
  ASSERT_EQ(ready.status, 200) << ready.head << ready.body;

  const RawResponse accepted = HttpOnce(port, "POST", "/v1/analyses", request);
  ASSERT_EQ(accepted.status, 202) << accepted.head << accepted.body;
  const auto op = nlohmann::json::parse(accepted.body, nullptr, false);
  ASSERT_FALSE(op.is_discarded()) << accepted.body;
  const std::string name = op.value("name", "");
  ASSERT_EQ(name.rfind("operations/", 0), 0u) << accepted.body;

  // Until the worker has picked it up (and it is not done yet): in flight.
  std::string state;
  for (const auto until = Clock::now() + 5s; Clock::now() < until && state != "running";
       std::this_thread::sleep_for(5ms)) {
    const RawResponse poll = HttpOnce(port, "GET", "/v1/" + name);
    const auto j = nlohmann::json::parse(poll.body, nullptr, false);
    if (!j.is_discarded() && j.contains("metadata")) state = j["metadata"].value("state", "");
    ASSERT_NE(state, "succeeded") << "the analysis finished before SIGTERM; make it slower";
  }
  ASSERT_EQ(state, "running") << server.Stderr();

  const double limit_s = grace_s + 3.0;
  const auto signalled = Clock::now();
  ASSERT_EQ(::kill(server.pid(), SIGTERM), 0);
  ASSERT_TRUE(server.Exited(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit_s))))
      << "still running " << limit_s << " s after SIGTERM\n"
      << server.Stderr();
  const double took_s = std::chrono::duration<double>(Clock::now() - signalled).count();
  ASSERT_TRUE(WIFEXITED(server.status())) << "killed by a signal\n" << server.Stderr();
  EXPECT_EQ(WEXITSTATUS(server.status()), 0) << server.Stderr();
  EXPECT_LE(took_s, limit_s);
  const std::string log = server.Stderr();
  EXPECT_NE(log.find(R"("event":"signal")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("signal":"SIGTERM")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("event":"stopped")"), std::string::npos) << log;
}

// A partition over a 2000-ν band (≈ 0.3 s here): it finishes within the 2 s grace period.
TEST(Serve, SigtermLetsARunningOperationFinishAndExitsZero) {
  SigtermWithOperationInFlight(
      R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},)"
      R"("band":{"nu":{"min":-3,"max":0.4,"count":2000}}})",
      2.0);
}

// The same at the finest sampling (≈ 1.5 s here) with a 0.3 s grace period: the operation
// is cancelled when the grace period ends, and the process still exits 0.
TEST(Serve, SigtermCancelsAnOperationPastTheGracePeriodAndExitsZero) {
  SigtermWithOperationInFlight(
      R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},)"
      R"("search":{"nu_samples":2000,"dwell_samples":2000},)"
      R"("band":{"nu":{"min":-3,"max":0.4,"count":2000},"singular_family_samples":2000,"bins":1000}})",
      0.3);
}

}  // namespace
}  // namespace pkbarrier::testing
