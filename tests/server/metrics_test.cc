// GET /metrics after real traffic (an analysis, a cache hit, a 404): `promtool check
// metrics` (Debian's prometheus) accepts the exposition, and the families follow the
// Prometheus conventions (HELP and TYPE on each, counters in _total, units in names).
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "support/command_run.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

// Where promtool is: $PROMTOOL, else on PATH, else Debian's /usr/bin/promtool; empty
// when none exists.
std::string FindPromtool() {
  if (const char* given = std::getenv("PROMTOOL"); given != nullptr && *given != '\0') return given;
  if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (std::size_t start = 0; start <= dirs.size();) {
      std::size_t end = dirs.find(':', start);
      if (end == std::string::npos) end = dirs.size();
      const std::filesystem::path candidate = std::filesystem::path(dirs.substr(start, end - start)) / "promtool";
      if (!candidate.parent_path().empty() && std::filesystem::exists(candidate)) return candidate.string();
      start = end + 1;
    }
  }
  return std::filesystem::exists("/usr/bin/promtool") ? "/usr/bin/promtool" : "";
}

// The exposition after an analysis, a cache hit of it and a 404, once the request
// metrics of all three are recorded (they are, after the response is written).
std::string ScrapeAfterTraffic(TestServer& s) {
  auto c = s.Client();
  EXPECT_EQ(PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=20"}})->status, 200);
  EXPECT_EQ(PostJson(c, "/v1/analyses", kEndpoints)->status, 200);  // the cache hit
  EXPECT_EQ(c.Get("/v1/operations/nope")->status, 404);
  const std::map<std::string, std::string> not_found = {{"route", "/v1/operations/{id}"}, {"method", "GET"}, {"code", "404"}};
  const std::map<std::string, std::string> posted = {{"route", "/v1/analyses"}, {"method", "POST"}, {"code", "200"}};
  // The access log (and its counter) runs after each response is sent, on the connection's
  // thread: wait until all three requests are counted, whatever their order.
  auto counted = [&](const std::string& b) {
    return MetricIn(b, "pkbarrier_http_requests_total", not_found) >= 1.0 &&
           MetricIn(b, "pkbarrier_http_requests_total", posted) >= 2.0;
  };
  std::string body = c.Get("/metrics")->body;
  for (int i = 0; i < 500 && !counted(body); ++i) {
    std::this_thread::sleep_for(10ms);
    body = c.Get("/metrics")->body;
  }
  return body;
}

TEST(Metrics, PromtoolAcceptsTheExpositionAfterTraffic) {
  const std::string promtool = FindPromtool();
  // Not a skip: CI installs Debian's prometheus (tools/install_deps.sh) for this check.
  ASSERT_FALSE(promtool.empty()) << "promtool not found: install Debian's prometheus package "
                                    "(tools/install_deps.sh) or set PROMTOOL";
  TestServer s;
  const std::string body = ScrapeAfterTraffic(s);
  const testing::CommandRun check = testing::RunWithStdin("'" + promtool + "' check metrics", body, "metrics");
  EXPECT_EQ(check.exit_code, 0) << check.output << "\n--- the exposition:\n" << body;
  EXPECT_EQ(check.output, "") << check.output;  // no lint findings either
}

TEST(Metrics, FamiliesFollowThePrometheusConventions) {
  TestServer s;
  auto c = s.Client();
  const std::string body = ScrapeAfterTraffic(s);
  std::map<std::string, std::string> types;  // family → TYPE
  std::set<std::string> helped;
  std::istringstream lines(body);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string hash, keyword, family, rest;
    words >> hash >> keyword >> family;
    if (hash != "#") continue;
    std::getline(words, rest);
    if (keyword == "HELP" && rest.size() > 1) helped.insert(family);
    if (keyword == "TYPE") types[family] = rest.substr(1);
  }
  for (const auto& [family, type] : types) {
    EXPECT_TRUE(helped.count(family)) << family << " has no HELP";
    EXPECT_EQ(family.rfind("pkbarrier_", 0), 0u) << family;
    const bool total = family.size() > 6 && family.compare(family.size() - 6, 6, "_total") == 0;
    EXPECT_EQ(total, type == "counter") << family << " is a " << type;
  }
  EXPECT_EQ(types["pkbarrier_http_requests_total"], "counter");
  EXPECT_EQ(types["pkbarrier_cache_hits_total"], "counter");
  EXPECT_EQ(types["pkbarrier_cache_misses_total"], "counter");
  EXPECT_EQ(types["pkbarrier_cache_bytes"], "gauge");
  EXPECT_EQ(types["pkbarrier_operation_duration_seconds"], "histogram");
  EXPECT_EQ(types["pkbarrier_queue_wait_seconds"], "histogram");
  // The traffic: one computation of the endpoints kind, one hit, one 404.
  EXPECT_EQ(MetricIn(body, "pkbarrier_operation_duration_seconds_count", {{"kind", "endpoints"}}), 1.0);
  EXPECT_EQ(MetricIn(body, "pkbarrier_computations_total", {{"kind", "endpoints"}, {"outcome", "ok"}}), 1.0);
  EXPECT_GE(MetricIn(body, "pkbarrier_cache_hits_total"), 1.0);
  EXPECT_GE(MetricIn(body, "pkbarrier_cache_misses_total"), 1.0);
  EXPECT_EQ(MetricIn(body, "pkbarrier_http_requests_total",
                     {{"route", "/v1/analyses"}, {"method", "POST"}, {"code", "200"}}),
            2.0);
  auto r = c.Get("/metrics");
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace
}  // namespace pkbarrier::server
