// Unit tests of the server's building blocks (no HTTP).
#include <gtest/gtest.h>

#include "config.h"
#include "job_queue.h"
#include "result_cache.h"

namespace pkbarrier::server {
namespace {

TEST(Config, FlagsWinOverEnvironment) {
  ServerConfig c;
  auto env = [](const char* n) -> const char* {
    if (std::string(n) == "PKB_PORT") return "9000";
    if (std::string(n) == "PKB_HOST") return "0.0.0.0";
    return nullptr;
  };
  EXPECT_FALSE(ParseServerConfig({"--port", "0", "--workers=3"}, env, &c));
  EXPECT_EQ(c.port, 0);
  EXPECT_EQ(c.host, "0.0.0.0");
  EXPECT_EQ(c.workers, 3);
  EXPECT_TRUE(ParseServerConfig({"--port", "70000"}, env, &c));
  EXPECT_TRUE(ParseServerConfig({"--bogus", "1"}, env, &c));
  ServerConfig d;
  EXPECT_FALSE(ParseServerConfig({}, nullptr, &d));
  EXPECT_EQ(d.host, "127.0.0.1");
  EXPECT_EQ(d.port, 8080);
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

}  // namespace
}  // namespace pkbarrier::server
