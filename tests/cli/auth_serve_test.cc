// `pkbarrier serve` with access tokens, as a process (issue 13, "who may do what"): a
// non-loopback --host without tokens is refused (exit 2) unless --insecure, which warns; a
// bad or unreadable tokens file is exit 2 naming the line; an operation's owner survives a
// kill -9 with --data-dir (another token still may not cancel it, its own may); and no
// token text appears in the log. Plain sockets (tests/support).
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <chrono>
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

const char kAlice[] = "alice-process-token-0123";  // read,submit, in the file
const char kBob[] = "bob-process-token-456789";    // read,submit, in PKB_TOKENS
const char kReader[] = "reader-process-token-abc";  // read, in the file

// ≈ 1.4 s of numerics each; `count` makes each one a new request.
std::string SlowPartition(int count) {
  return R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
         R"("target":{"contour_semi_minor_ft":2000}},"search":{"nu_samples":2000,"dwell_samples":2000},)"
         R"("band":{"nu":{"min":-3,"max":0.4,"count":)" +
         std::to_string(count) + "}}}";
}

std::string Bearer(const std::string& token) { return "Authorization: Bearer " + token + "\r\n"; }

std::string WriteFile(const TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.File(name);
  std::ofstream(path) << text;
  return path;
}

// Runs `serve args...` and expects it to exit with `code` within 10 s; returns its stderr.
std::string ExpectExit(const std::vector<std::string>& args, int code) {
  ServeProcess server(PKB_CLI_PATH);
  EXPECT_TRUE(server.Start(args));
  EXPECT_TRUE(server.Exited(10s)) << server.Stderr();
  EXPECT_TRUE(WIFEXITED(server.status())) << server.Stderr();
  EXPECT_EQ(WEXITSTATUS(server.status()), code) << server.Stderr();
  return server.Stderr();
}

int WaitReady(ServeProcess& server) {
  const int port = server.WaitForPort(10s);
  for (const auto until = Clock::now() + 10s; port > 0 && Clock::now() < until; std::this_thread::sleep_for(20ms)) {
    if (HttpOnce(port, "GET", "/readyz").status == 200) return port;
  }
  return -1;
}

TEST(AuthServe, ANonLoopbackHostWithoutTokensIsRefusedUnlessInsecure) {
  for (const char* host : {"0.0.0.0", "::"}) {
    const std::string err = ExpectExit({"serve", "--host", host, "--port", "0"}, 2);
    EXPECT_NE(err.find("--tokens-file"), std::string::npos) << err;
    EXPECT_NE(err.find("PKB_TOKENS"), std::string::npos) << err;
    EXPECT_NE(err.find("--insecure"), std::string::npos) << err;
  }
  ServeProcess insecure(PKB_CLI_PATH);
  ASSERT_TRUE(insecure.Start({"serve", "--host", "0.0.0.0", "--port", "0", "--insecure", "--workers", "1"}));
  ASSERT_GT(insecure.WaitForPort(10s), 0) << insecure.Stderr();
  const std::string log = insecure.Stderr();
  const std::size_t warning = log.find(R"("event":"insecure")");
  ASSERT_NE(warning, std::string::npos) << log;
  const std::size_t line = log.rfind('\n', warning) + 1;  // npos + 1 = 0 on the first line
  EXPECT_LT(log.find(R"("level":"warning")", line), warning) << log;
  ASSERT_TRUE(insecure.Signal(SIGTERM));
  ASSERT_TRUE(insecure.Exited(10s));
  EXPECT_EQ(WEXITSTATUS(insecure.status()), 0);
}

TEST(AuthServe, ABadOrUnreadableTokensFileExitsTwoNamingTheLine) {
  TempDir dir;
  const std::string short_token =
      WriteFile(dir, "short", std::string("# tokens\nread,submit ") + kAlice + "\nread tiny-secret-1\n");
  std::string err = ExpectExit({"serve", "--port", "0", "--tokens-file", short_token}, 2);
  EXPECT_NE(err.find("line 3: the token is shorter than 16 characters"), std::string::npos) << err;
  EXPECT_EQ(err.find("tiny-secret-1"), std::string::npos) << err;
  EXPECT_EQ(err.find(kAlice), std::string::npos) << err;
  const std::string bad_scope = WriteFile(dir, "scope", std::string("admin ") + kAlice + "\n");
  err = ExpectExit({"serve", "--port", "0", "--tokens-file", bad_scope}, 2);
  EXPECT_NE(err.find("line 1: the first field is not a list of scopes"), std::string::npos) << err;
  err = ExpectExit({"serve", "--port", "0", "--tokens-file", dir.File("missing")}, 2);
  EXPECT_NE(err.find("cannot be read"), std::string::npos) << err;
}

TEST(AuthServe, OwnersSurviveAKillNineAndNoTokenIsLogged) {
  TempDir dir;
  const std::string tokens =
      WriteFile(dir, "tokens", std::string("read,submit ") + kAlice + "\nread " + kReader + "\n");
  const std::string data = dir.File("data");
  const std::vector<std::string> args = {"serve",       "--host",        "127.0.0.1", "--port",   "0",
                                         "--workers",   "1",             "--grace-s", "0.2",      "--data-dir",
                                         data,          "--tokens-file", tokens,      "--log-level", "debug"};
  ::setenv("PKB_TOKENS", (std::string("read,submit ") + kBob).c_str(), 1);
  std::string log;
  std::string last;  // alice's last operation: queued behind the others
  {
    ServeProcess first(PKB_CLI_PATH);
    ASSERT_TRUE(first.Start(args));
    const int port = WaitReady(first);
    ASSERT_GT(port, 0) << first.Stderr();
    EXPECT_EQ(HttpOnce(port, "POST", "/v1/analyses", SlowPartition(101)).status, 401);
    EXPECT_EQ(HttpOnce(port, "POST", "/v1/analyses", SlowPartition(101), Bearer(kReader)).status, 403);
    EXPECT_EQ(HttpOnce(port, "GET", "/v1/operations", "", Bearer("wrong-process-token-000")).status, 401);
    for (int i = 0; i < 3; ++i) {
      const RawResponse accepted = HttpOnce(port, "POST", "/v1/analyses", SlowPartition(101 + i), Bearer(kAlice));
      ASSERT_EQ(accepted.status, 202) << accepted.head << accepted.body;
      last = "/v1/" + json::parse(accepted.body).value("name", "");
    }
    EXPECT_EQ(HttpOnce(port, "GET", last, "", Bearer(kBob)).status, 200);
    log += first.Stderr();
    ASSERT_TRUE(first.Signal(SIGKILL));
    ASSERT_TRUE(first.Exited(10s));
  }
  {
    ServeProcess second(PKB_CLI_PATH);
    ASSERT_TRUE(second.Start(args));
    const int port = WaitReady(second);
    ASSERT_GT(port, 0) << second.Stderr();
    const RawResponse by_bob = HttpOnce(port, "POST", last + ":cancel", "", Bearer(kBob));
    EXPECT_EQ(by_bob.status, 403) << by_bob.body;
    EXPECT_NE(by_bob.body.find("https://pkbarrier.dev/problems/forbidden"), std::string::npos) << by_bob.body;
    const RawResponse by_alice = HttpOnce(port, "POST", last + ":cancel", "", Bearer(kAlice));
    EXPECT_EQ(by_alice.status, 200) << by_alice.body;
    EXPECT_EQ(json::parse(by_alice.body, nullptr, false)["metadata"].value("state", ""), "cancelled") << by_alice.body;
    log += second.Stderr();
    ASSERT_TRUE(second.Signal(SIGTERM));
    ASSERT_TRUE(second.Exited(10s));
  }
  ::unsetenv("PKB_TOKENS");
  EXPECT_NE(log.find(R"("access_tokens":3)"), std::string::npos) << log;
  for (const char* token : {kAlice, kBob, kReader, "wrong-process-token-000"}) {
    EXPECT_EQ(log.find(token), std::string::npos) << token << " is in the log:\n" << log;
  }
}

}  // namespace
}  // namespace pkbarrier::testing
