// Unit tests of the server's building blocks (no HTTP).
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <regex>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "config.h"
#include "progress_line.h"
#include "job_queue.h"
#include "result_cache.h"
#include "routes/route_table.h"

namespace pkbarrier::server {
namespace {

// Sets environment variables for the scope of a test (CLI11 reads the real environment).
class ScopedEnv {
 public:
  explicit ScopedEnv(std::vector<std::pair<std::string, std::string>> vars) : vars_(std::move(vars)) {
    for (const auto& [name, value] : vars_) ::setenv(name.c_str(), value.c_str(), 1);
  }
  ~ScopedEnv() {
    for (const auto& [name, value] : vars_) ::unsetenv(name.c_str());
  }

 private:
  std::vector<std::pair<std::string, std::string>> vars_;
};

TEST(Config, FlagsWinOverEnvironment) {
  {
    ScopedEnv env({{"PKB_PORT", "9000"}, {"PKB_HOST", "0.0.0.0"}});
    const auto parsed = ParseServeCommandLine({"--port", "0", "--workers=3"});
    ASSERT_TRUE(parsed) << parsed.error();
    const ServerConfig& c = parsed.value().config;
    EXPECT_EQ(c.port, 0);
    EXPECT_EQ(c.host, "0.0.0.0");
    EXPECT_EQ(c.workers, 3);
    EXPECT_FALSE(ParseServeCommandLine({"--port", "70000"}));
    EXPECT_FALSE(ParseServeCommandLine({"--bogus", "1"}));
  }
  const auto defaults = ParseServeCommandLine({});
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults.value().config.host, "127.0.0.1");
  EXPECT_EQ(defaults.value().config.port, 8080);
  EXPECT_FALSE(defaults.value().help);
  EXPECT_TRUE(ParseServeCommandLine({"--port", "1", "--help"}).value().help);
}

TEST(Config, ANonFiniteValueIsRefusedNamingTheFlag) {
  for (const char* flag : {"--lease-s", "--deadline-s", "--grace-s", "--operation-ttl-s", "--max-work-s"}) {
    for (const char* value : {"nan", "NaN", "inf", "-inf"}) {
      const auto parsed = ParseServeCommandLine({flag, value});
      ASSERT_FALSE(parsed) << flag << " " << value;
      EXPECT_NE(parsed.error().find(flag), std::string::npos) << parsed.error();
    }
  }
  {
    ScopedEnv env({{"PKB_LEASE_S", "nan"}, {"PKB_GRACE_S", "1"}});
    const auto parsed = ParseServeCommandLine({});
    ASSERT_FALSE(parsed);
    EXPECT_NE(parsed.error().find("PKB_LEASE_S"), std::string::npos) << parsed.error();
  }
  EXPECT_TRUE(ParseServeCommandLine({"--lease-s", "2.5", "--deadline-s", "1e3"}));
}

TEST(JobQueue, BoundedAllOrNothing) {
  InMemoryJobQueue q(2);
  EXPECT_TRUE(q.TryPush({"a"}));
  EXPECT_FALSE(q.TryPush({"b", "c"}));
  EXPECT_TRUE(q.TryPush({"b"}));
  EXPECT_EQ(*q.Pop(), "a");
  q.Close();
  EXPECT_EQ(*q.Pop(), "b");
  EXPECT_FALSE(q.Pop());
}

TEST(LruResultCache, EvictsLeastRecentlyUsedByBytes) {
  LruResultCache cache(10);
  auto entry = [](std::string body) { return std::make_shared<CachedResult>(CachedResult{std::move(body), Status::kOk, "", {}}); };
  cache.Put("a", entry("aaaa"));
  cache.Put("b", entry("bbbb"));
  ASSERT_TRUE(cache.Get("a"));  // a is now most recent
  cache.Put("c", entry("cccc"));
  EXPECT_TRUE(cache.Get("a"));
  EXPECT_FALSE(cache.Get("b"));
  EXPECT_TRUE(cache.Get("c"));
  EXPECT_EQ(cache.Bytes(), 8u);
  cache.Put("big", entry(std::string(11, 'x')));  // larger than the budget: not kept
  EXPECT_FALSE(cache.Peek("big"));
  EXPECT_EQ(cache.Hits(), 3u);
  EXPECT_EQ(cache.Misses(), 1u);
}

// A result held for its first reader (PutHeld) is never evicted to make room; its first
// Read makes it an ordinary entry, and a lapsed hold makes it the oldest one.
TEST(LruResultCache, AHeldResultStaysUntilItsFirstReadOrTheEndOfItsHold) {
  LruResultCache cache(10);
  auto entry = [](std::string body) { return std::make_shared<CachedResult>(CachedResult{std::move(body), Status::kOk, "", {}}); };
  const auto later = std::chrono::steady_clock::now() + std::chrono::hours(1);
  cache.PutHeld("a", entry("aaaa"), later);
  cache.PutHeld("b", entry("bbbb"), later);
  EXPECT_EQ(cache.HeldBytes(), 8u);
  cache.Put("c", entry("cccc"));  // evictable: no room beside the held ones, not kept
  EXPECT_FALSE(cache.Peek("c"));
  cache.PutHeld("d", entry("dddd"), later);  // held: kept, the bound passed by 2 bytes
  EXPECT_EQ(cache.Bytes(), 12u);
  EXPECT_EQ(cache.HeldBytes(), 12u);
  ASSERT_TRUE(cache.Get("a"));  // a submission's hit is not a read: still held
  EXPECT_EQ(cache.HeldBytes(), 12u);
  ASSERT_TRUE(cache.Read("a"));  // its first read: evictable, but the most recent
  EXPECT_EQ(cache.HeldBytes(), 8u);
  EXPECT_EQ(cache.Bytes(), 12u) << "nothing else is evictable, so a stays";
  ASSERT_TRUE(cache.Read("b"));  // now a, the older read one, goes for the bound
  EXPECT_FALSE(cache.Peek("a"));
  EXPECT_TRUE(cache.Peek("b"));
  EXPECT_TRUE(cache.Peek("d"));
  EXPECT_EQ(cache.Bytes(), 8u);
  EXPECT_EQ(cache.HeldBytes(), 4u);
  // A hold that has lapsed: an ordinary entry, the oldest, evicted first.
  cache.PutHeld("e", entry("ee"), std::chrono::steady_clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(cache.HeldBytes(), 4u);
  cache.Put("f", entry("ffff"));
  EXPECT_FALSE(cache.Peek("e"));
  EXPECT_FALSE(cache.Peek("b")) << "the read one goes before a held one";
  EXPECT_TRUE(cache.Peek("d"));
  EXPECT_TRUE(cache.Peek("f"));
  // Larger than the whole bound: not kept, held or not.
  cache.PutHeld("big", entry(std::string(11, 'x')), later);
  EXPECT_FALSE(cache.Peek("big"));
  EXPECT_EQ(cache.Entries(), 2u);
}

// The one route table drives httplib's patterns, the Allow header and the route labels:
// they agree for every route, and each path matches one route only.
TEST(RouteTable, PatternsTemplatesAndAllowAgree) {
  std::set<std::string> templates;
  for (const Route& route : RouteTable()) {
    EXPECT_TRUE(templates.insert(route.path_template).second) << route.path_template;
    const std::string path = std::regex_replace(route.path_template, std::regex(R"(\{[a-z]+\})"), "abc123");
    EXPECT_TRUE(std::regex_match(path, std::regex(route.HttplibPattern()))) << path;
    EXPECT_TRUE(route.Matches(path)) << path;
    EXPECT_EQ(FindRoute(path), &route) << path;
    const std::string allow = route.Allow();
    EXPECT_EQ(allow.substr(allow.size() - 7), "OPTIONS") << allow;
    for (const Endpoint& e : route.endpoints) EXPECT_NE(allow.find(MethodToString(e.method)), std::string::npos);
  }
  EXPECT_EQ(FindRoute("/v1/operations/abc:cancel")->path_template, "/v1/operations/{id}:cancel");
  EXPECT_EQ(FindRoute("/v1/operations/abc/events")->path_template, "/v1/operations/{id}/events");
  EXPECT_EQ(FindRoute("/v1/results/abc")->Allow(), "GET, HEAD, OPTIONS");
  EXPECT_EQ(FindRoute("/v1/batches")->Allow(), "POST, OPTIONS");
  EXPECT_EQ(FindRoute("/v1/operations/"), nullptr);  // a parameter is never empty
  EXPECT_EQ(FindRoute("/openapi-json"), nullptr);    // '.' is literal in the pattern too
  EXPECT_FALSE(std::regex_match("/openapi-json", std::regex(FindRoute("/openapi.json")->HttplibPattern())));
  EXPECT_EQ(FindRoute("/v2/nothing"), nullptr);
}

// The CLI's progress line: its text, one write per interval, and the erase at the end.
TEST(ProgressLine, TextRateAndErase) {
  EXPECT_EQ(cli::ProgressLine::Text(0.0, 0.0), "[  0%]    0.0 s elapsed");
  EXPECT_EQ(cli::ProgressLine::Text(0.5, 10.0), "[ 50%]   10.0 s elapsed, about 10 s left");
  EXPECT_EQ(cli::ProgressLine::Text(0.25, 3.0), "[ 25%]    3.0 s elapsed, about 9 s left");
  EXPECT_EQ(cli::ProgressLine::Text(1.0, 4.0), "[100%]    4.0 s elapsed");
  using Clock = cli::ProgressLine::Clock;
  Clock::time_point now{};
  std::ostringstream err;
  cli::ProgressLine line(err, true, std::chrono::milliseconds(200), [&now] { return now; });
  line.Update(0.1);                              // the first update is written at once
  now += std::chrono::milliseconds(50);
  line.Update(0.2);                              // within the interval: not written
  now += std::chrono::milliseconds(200);
  line.Update(0.3);
  const std::string written = err.str();
  EXPECT_EQ(std::count(written.begin(), written.end(), '\r'), 2);
  EXPECT_NE(written.find("[ 30%]"), std::string::npos);
  EXPECT_EQ(written.find("[ 20%]"), std::string::npos);
  line.Finish();
  const std::string all = err.str();
  EXPECT_EQ(all.back(), '\r');  // erased: blanks over the line, cursor back at its start
  std::ostringstream silent;
  cli::ProgressLine off(silent, false);
  off.Update(0.5);
  off.Finish();
  EXPECT_TRUE(silent.str().empty());
}

}  // namespace
}  // namespace pkbarrier::server
