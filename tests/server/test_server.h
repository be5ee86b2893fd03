// The in-process test server (a real HttpServer on 127.0.0.1:0 over a real AnalysisService)
// and what the HTTP tests share: requests of every kind, a real httplib::Client, and
// checks of problem documents and metrics.
#ifndef PKBARRIER_TESTS_SERVER_TEST_SERVER_H_
#define PKBARRIER_TESTS_SERVER_TEST_SERVER_H_

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include "analysis_service.h"
#include "http_server.h"
#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/validation.h"
#include "support/wait_until.h"
#if __has_include("pkbarrier/api/openapi.h")
#include "pkbarrier/api/openapi.h"
#define PKB_TEST_HAVE_OPENAPI 1
#endif
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {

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
inline std::string Endpoints(int count) {
  json j = json::parse(kEndpoints);
  j["nu"]["count"] = count;
  return j.dump();
}

// What a test-only analysis answers when it notices its cancellation.
inline api::AnalysisResult CancelledResult() {
  return api::AnalysisResult{Status::kCancelled, "cancelled", json{{"status", "cancelled"}}, std::nullopt};
}

// Test-only analysis: sleeps `ms` in 5 ms slices, honouring cancellation, then runs the
// real analysis.
inline AnalysisFunction SlowAnalysis(int ms, std::atomic<int>* calls = nullptr) {
  return [ms, calls](const api::ResolvedAnalysis& r, const RunContext& run) {
    if (calls) ++*calls;
    for (int i = 0; i < ms / 5; ++i) {
      if (run.Cancelled()) return CancelledResult();
      run.Progress(static_cast<double>(i) / (ms / 5.0));
      std::this_thread::sleep_for(5ms);
    }
    return api::RunAnalysis(r, run);
  };
}

// Test-only gate that holds analyses until the test opens it, so that a test can act while
// an analysis is surely still running (a fixed sleep is not sure on a loaded machine).
// Declare it before the TestServer (it must outlive the workers) and an OpenOnExit after it.
struct AnalysisGate {
  std::atomic<bool> open{false};
  std::atomic<int> entered{0};  // analyses that reached the gate
  void Open() { open = true; }
};
struct OpenOnExit {  // opens the gate when a test ends early (a failed ASSERT)
  AnalysisGate& gate;
  ~OpenOnExit() { gate.Open(); }
};
// Test-only analysis: waits at `gate` in 5 ms slices (at most 60 s, so that a broken test
// cannot hang), honouring cancellation unless `cancellable` is false, then runs the real
// analysis (ignoring the cancellation too when not cancellable).
inline AnalysisFunction GatedAnalysis(AnalysisGate* gate, bool cancellable = true, std::atomic<int>* calls = nullptr) {
  return [gate, cancellable, calls](const api::ResolvedAnalysis& r, const RunContext& run) {
    if (calls) ++*calls;
    ++gate->entered;
    for (const auto until = std::chrono::steady_clock::now() + 60s;
         !gate->open && std::chrono::steady_clock::now() < until;) {
      if (cancellable && run.Cancelled()) return CancelledResult();
      std::this_thread::sleep_for(5ms);
    }
    return api::RunAnalysis(r, cancellable ? run : RunContext{});
  };
}

using testing::WaitUntil;

// Keeps the log lines (their JSON payloads) for the tests that read the log.
class CapturingSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::vector<std::string> Lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    lines_.emplace_back(msg.payload.data(), msg.payload.size());
  }
  void flush_() override {}

 private:
  std::vector<std::string> lines_;
};

class TestServer {
 public:
  // `tokens`: the bearer tokens it accepts (access_tokens.h); none: no authentication.
  explicit TestServer(ServerConfig config = {}, AnalysisFunction analyze = nullptr, AccessTokens tokens = {})
      : config_(config) {
    config_.host = "127.0.0.1";
    config_.port = 0;
    if (config_.workers == 0) config_.workers = 2;
    config_.keep_alive_s = 1;
    sink_ = std::make_shared<CapturingSink>();
    logger_ = std::make_shared<spdlog::logger>("test", sink_);
    ServiceOptions o;
    o.workers = config_.workers;
    o.queue_capacity = config_.queue_capacity;
    o.operation_ttl_s = config_.operation_ttl_s;
    o.deadline_s = config_.deadline_s;
    o.cache_bytes = config_.cache_bytes;
    o.budget = config_.RequestBudget();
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
    http_ = std::make_unique<HttpServer>(config_, service_.get(), &metrics_, logger_, openapi, std::move(tokens));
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
    // Long enough that only a hang runs out of it: a 1,000-item sweep of a 1 MB base takes
    // 40-50 s under ASan on a loaded 2-core machine (the hostile suite; 30 s was passed).
    c.set_read_timeout(300, 0);
    return c;
  }
  AnalysisService& service() { return *service_; }
  HttpServer& http() { return *http_; }
  Metrics& metrics() { return metrics_; }
  // The log lines so far, each a JSON object.
  std::vector<json> Log() const {
    std::vector<json> out;
    for (const std::string& line : sink_->Lines()) out.push_back(json::parse(line, nullptr, false));
    return out;
  }

 private:
  ServerConfig config_;
  std::shared_ptr<CapturingSink> sink_;
  std::shared_ptr<spdlog::logger> logger_;
  Metrics metrics_;
  std::unique_ptr<AnalysisService> service_;
  std::unique_ptr<HttpServer> http_;
  int port_ = -1;
};

inline httplib::Result PostJson(httplib::Client& c, const std::string& path, const std::string& body,
                         httplib::Headers headers = {}) {
  return c.Post(path.c_str(), headers, body, "application/json");
}

inline json PollDone(httplib::Client& c, const std::string& location) {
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

inline void ExpectProblem(const httplib::Result& r, int status) {
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, status) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << r->body;
  const json p = json::parse(r->body, nullptr, false);
  ASSERT_FALSE(p.is_discarded()) << r->body;
  EXPECT_EQ(p.value("status", 0), status);
  EXPECT_TRUE(p.contains("type"));
  EXPECT_TRUE(p.contains("title"));
}

// One sample of the Prometheus text exposition: name{labels} value.
struct MetricSample {
  std::string name;
  std::map<std::string, std::string> labels;
  double value = 0.0;
};

// The samples of an exposition (comment lines skipped; label values unescaped).
inline std::vector<MetricSample> ParseMetrics(const std::string& text) {
  std::vector<MetricSample> samples;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    MetricSample s;
    std::size_t i = line.find_first_of("{ ");
    s.name = line.substr(0, i);
    if (i < line.size() && line[i] == '{') {
      ++i;
      while (i < line.size() && line[i] != '}') {
        const std::size_t eq = line.find('=', i);
        const std::string key = line.substr(i, eq - i);
        std::string value;
        for (i = eq + 2; i < line.size() && line[i] != '"'; ++i) {
          if (line[i] == '\\' && i + 1 < line.size()) {
            ++i;
            value += line[i] == 'n' ? '\n' : line[i];
          } else {
            value += line[i];
          }
        }
        s.labels[key] = value;
        ++i;                                       // the closing quote
        if (i < line.size() && line[i] == ',') ++i;
      }
      ++i;  // '}'
    }
    s.value = std::stod(line.substr(i));
    samples.push_back(std::move(s));
  }
  return samples;
}

// The value of the sample `name` with exactly `labels` in the exposition `text`; 0 when
// there is none.
inline double MetricIn(const std::string& text, const std::string& name,
                       const std::map<std::string, std::string>& labels = {}) {
  for (const MetricSample& s : ParseMetrics(text)) {
    if (s.name == name && s.labels == labels) return s.value;
  }
  return 0;
}

// The same, scraped from the server's /metrics; −1 when it does not answer.
inline double Metric(httplib::Client& c, const std::string& name, const std::map<std::string, std::string>& labels = {}) {
  auto r = c.Get("/metrics");
  if (!r) return -1;
  return MetricIn(r->body, name, labels);
}

}  // namespace pkbarrier::server

#endif  // PKBARRIER_TESTS_SERVER_TEST_SERVER_H_
