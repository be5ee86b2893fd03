// Connection abuse against the real `pkbarrier serve` (issue 12, "Connections"): slow
// connections that trickle a request head, a head of 1,000,000 fields, pipelined requests
// in one write, and a second server on a port in use. Plain sockets (tests/support).
//
// Bounds: the issue's acceptance is "a normal client still gets a cached result within
// 1 s" and "SIGTERM exits within the grace period"; both are asserted as such. Everything
// else has wide margins (seconds where the expected figure is milliseconds), so that a
// loaded 2-core machine cannot break it. The measured figures are printed (and recorded
// as test properties) for bench/RESULTS.md.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/raw_http.h"
#include "support/serve_process.h"
#include "support/wait_until.h"

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;
using namespace std::chrono_literals;

// A cheap analysis (a few ms), cached after its first run.
constexpr const char* kEndpoints =
    R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
    R"("target":{"contour_semi_minor_ft":2000}},"nu":{"min":-1,"max":0.4,"count":15}})";

// The executable under test: the build's, or $PKB_HOSTILE_BINARY (to replay the suite
// against another build, e.g. the one before a fix, and see it fail).
std::string Binary() {
  const char* other = std::getenv("PKB_HOSTILE_BINARY");
  return other && *other ? other : PKB_CLI_PATH;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// `pkbarrier serve` on a free port of 127.0.0.1 with `extra` flags; fails the test when
// it does not start.
class Server {
 public:
  explicit Server(const std::vector<std::string>& extra = {}) : process_(Binary()) {
    std::vector<std::string> args = {"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_TRUE(process_.Start(args));
    port_ = process_.WaitForPort(30s);
    EXPECT_GT(port_, 0) << process_.Stderr();
  }
  int port() const { return port_; }
  ServeProcess& process() { return process_; }

  // Analyses kEndpoints (waiting for it) and returns its result's path.
  std::string CachedResultPath() {
    const RawResponse r = HttpOnce(port_, "POST", "/v1/analyses", kEndpoints, "Prefer: wait=30\r\n", 60s);
    EXPECT_EQ(r.status, 200) << r.head << r.body;
    const std::string location = r.Header("Content-Location");  // the result's path
    EXPECT_EQ(location.rfind("/v1/results/", 0), 0u) << r.head;
    return location;
  }

 private:
  ServeProcess process_;
  int port_ = -1;
};

// The descriptors this test process may open: 500 slow connections need more than a
// default soft limit of 1024 leaves once the server's own are counted elsewhere; raised to
// the hard limit.
void RaiseDescriptorLimit() {
  rlimit l{};
  if (::getrlimit(RLIMIT_NOFILE, &l) == 0 && l.rlim_cur < l.rlim_max) {
    l.rlim_cur = l.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &l);
  }
}

// N connections that each send one byte of a request head every `period`, from one
// thread, until stopped: the head never ends.
class SlowClients {
 public:
  SlowClients(int port, int n, Clock::duration period) {
    for (int i = 0; i < n; ++i) connections_.emplace_back(port);
    thread_ = std::thread([this, period] {
      const std::string head = "GET /livez HTTP/1.1\r\nHost: slow\r\nX-Slow: ";
      std::size_t at = 0;
      while (!stop_) {
        const std::string byte(1, at < head.size() ? head[at] : 'a');
        ++at;
        for (RawConnection& c : connections_) c.Send(byte);
        for (auto until = Clock::now() + period; !stop_ && Clock::now() < until;) std::this_thread::sleep_for(20ms);
      }
    });
  }
  ~SlowClients() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // How many the server has not closed (checked after Stop()).
  int StillOpen() {
    int open = 0;
    for (RawConnection& c : connections_) open += c.connected() && !c.WaitClosed(1ms) ? 1 : 0;
    return open;
  }
  int size() const { return static_cast<int>(connections_.size()); }

 private:
  std::vector<RawConnection> connections_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// During `n` slow connections (a byte every 3 s, for 9 s of them), a normal client on a new
// connection gets the cached result every 300 ms, each within 1 s; then SIGTERM, with the
// slow connections still open, exits 0 within the grace period (20 s, the default). The
// request deadline is raised to 120 s so that no slow connection is ended by it: what keeps
// the service up is that a waiting connection holds no HTTP thread.
void SlowConnectionsDoNotDenyService(int n) {
  RaiseDescriptorLimit();
  Server s({"--request-timeout-s", "120", "--max-connections", "1024"});
  ASSERT_GT(s.port(), 0);
  const std::string result = s.CachedResultPath();
  SlowClients slow(s.port(), n, 3s);
  std::this_thread::sleep_for(500ms);  // every slow connection has sent its first byte
  double worst_ms = 0;
  int answered = 0, requests = 0;
  for (const auto until = Clock::now() + 9s; Clock::now() < until; ++requests) {
    const auto t0 = Clock::now();
    const RawResponse r = HttpOnce(s.port(), "GET", result, "", "", 10s);
    const double ms = Ms(Clock::now() - t0);
    worst_ms = std::max(worst_ms, ms);
    if (r.status == 200) ++answered;
    EXPECT_EQ(r.status, 200) << "request " << requests;
    EXPECT_LT(ms, 1000.0) << "request " << requests;
    std::this_thread::sleep_for(300ms);
  }
  slow.Stop();
  EXPECT_EQ(slow.StillOpen(), n);  // none refused or cut off: they were all served alongside
  EXPECT_GE(requests, 5);
  EXPECT_EQ(answered, requests);
  const auto t0 = Clock::now();
  ASSERT_TRUE(s.process().Signal(SIGTERM));
  const bool exited = s.process().Exited(30s);
  const double exit_ms = Ms(Clock::now() - t0);
  ASSERT_TRUE(exited) << "no exit 30 s after SIGTERM";
  EXPECT_TRUE(WIFEXITED(s.process().status()) && WEXITSTATUS(s.process().status()) == 0) << s.process().status();
  EXPECT_LT(exit_ms, 20000.0);
  std::printf("%d slow connections: %d cached reads, worst %.1f ms; SIGTERM -> exit in %.0f ms\n", n, requests,
              worst_ms, exit_ms);
  ::testing::Test::RecordProperty("worst_read_ms", static_cast<int>(worst_ms));
  ::testing::Test::RecordProperty("sigterm_exit_ms", static_cast<int>(exit_ms));
}

TEST(HostileConnections, SixtyFourSlowConnectionsDoNotDenyServiceOrHoldTheShutdown) {
  SlowConnectionsDoNotDenyService(64);
}

TEST(HostileConnections, FiveHundredSlowConnectionsDoNotDenyServiceOrHoldTheShutdown) {
  SlowConnectionsDoNotDenyService(500);
}

// 1,000,000 header fields (12.9 MB) are answered 431 after the head limit (64 KiB by
// default) without the rest being kept: quickly (within 10 s, from the first byte; the
// issue measured 200 after reading it all) and with the server's peak RSS (VmHWM) growing
// by at most 8 MiB, less than the head itself, so that a server that buffered it fails.
// The server answers normally afterwards.
TEST(HostileConnections, AMillionHeaderFieldsAreRefusedWithoutBeingKept) {
  Server s;
  ASSERT_GT(s.port(), 0);
  ASSERT_EQ(HttpOnce(s.port(), "GET", "/livez").status, 200);
  const std::string result = s.CachedResultPath();
  ASSERT_EQ(HttpOnce(s.port(), "GET", result).status, 200);
  const long peak_before = s.process().PeakRssKiB();
  ASSERT_GT(peak_before, 0);
  std::string head = "GET /livez HTTP/1.1\r\nHost: a\r\n";
  head.reserve(14'000'000);
  for (int i = 0; i < 1'000'000; ++i) head += "X-" + std::to_string(i) + ": y\r\n";
  head += "\r\n";
  RawConnection c(s.port());
  const auto t0 = Clock::now();
  const std::size_t sent = c.SendUntilAnswered(head, 30s);
  const RawResponse r = c.ReadResponse(10s);
  const double ms = Ms(Clock::now() - t0);
  EXPECT_EQ(r.status, 431) << r.head << r.body;
  EXPECT_EQ(r.Header("Content-Type"), "application/problem+json");
  EXPECT_EQ(json::parse(r.body, nullptr, false).value("type", ""), "https://pkbarrier.dev/problems/headers-too-large");
  EXPECT_LT(ms, 10000.0);
  // How much was sent says nothing: after its answer the server drains (reads and discards)
  // the rest for a while so that the client reads the 431 rather than a reset. The memory
  // bound below is what tells a server that buffered the head.
  const long peak_after = s.process().PeakRssKiB();
  EXPECT_LT(peak_after - peak_before, 8 * 1024) << "VmHWM " << peak_before << " -> " << peak_after << " KiB";
  EXPECT_EQ(HttpOnce(s.port(), "GET", result).status, 200);
  std::printf("1,000,000 fields (%zu bytes): %d after %.1f ms, %zu bytes sent; VmHWM %ld -> %ld KiB\n", head.size(),
              r.status, ms, sent, peak_before, peak_after);
  ::testing::Test::RecordProperty("refused_after_ms", static_cast<int>(ms));
  ::testing::Test::RecordProperty("peak_rss_growth_kib", static_cast<int>(peak_after - peak_before));
}

// A request head must arrive within --request-timeout-s of its first byte: a connection
// that trickles one is answered 408 and closed; one that sends nothing is closed without an
// answer. (1 s here; asserted within 15 s.)
TEST(HostileConnections, AHeadThatDoesNotArriveInTimeIs408AndClosed) {
  Server s({"--request-timeout-s", "1"});
  ASSERT_GT(s.port(), 0);
  RawConnection trickle(s.port()), silent(s.port());
  ASSERT_TRUE(trickle.Send("GET /livez HTTP/1.1\r\nHost: a\r\n"));
  const RawResponse r = trickle.ReadResponse(15s);
  EXPECT_EQ(r.status, 408) << r.head;
  EXPECT_EQ(json::parse(r.body, nullptr, false).value("type", ""), "https://pkbarrier.dev/problems/request-timeout");
  EXPECT_TRUE(trickle.WaitClosed(15s));
  EXPECT_TRUE(silent.WaitClosed(15s));
  EXPECT_EQ(silent.ReadResponse(0ms).status, -1);  // nothing was sent to it
  EXPECT_EQ(HttpOnce(s.port(), "GET", "/livez").status, 200);
}

// Beyond --max-connections, with none idle, a new connection is refused at once (503
// too-many-connections, Retry-After); an idle keep-alive connection is closed to make room
// instead; once the busy ones go, new clients are served.
TEST(HostileConnections, BeyondTheConnectionCapANewConnectionIsRefusedAtOnce) {
  Server s({"--max-connections", "8", "--request-timeout-s", "60"});
  ASSERT_GT(s.port(), 0);
  {
    std::vector<RawConnection> reading;
    for (int i = 0; i < 8; ++i) {
      reading.emplace_back(s.port());
      ASSERT_TRUE(reading.back().Send("GET /livez HTTP/1.1\r\n"));  // a head that does not end
    }
    std::this_thread::sleep_for(300ms);
    RawConnection ninth(s.port());
    const auto t0 = Clock::now();
    const RawResponse refused = ninth.ReadResponse(10s);
    EXPECT_LT(Ms(Clock::now() - t0), 10000.0);
    EXPECT_EQ(refused.status, 503) << refused.head;
    EXPECT_EQ(json::parse(refused.body, nullptr, false).value("type", ""),
              "https://pkbarrier.dev/problems/too-many-connections");
    EXPECT_FALSE(refused.Header("Retry-After").empty());
  }  // the eight hang up
  RawResponse served;
  for (const auto until = Clock::now() + 10s; Clock::now() < until && served.status != 200;) {
    served = HttpOnce(s.port(), "GET", "/livez");
    if (served.status != 200) std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(served.status, 200);
  // Eight idle keep-alive connections do not keep a ninth client out.
  std::vector<RawConnection> idle;
  for (int i = 0; i < 8; ++i) {
    idle.emplace_back(s.port());
    ASSERT_TRUE(idle.back().Send("GET /livez HTTP/1.1\r\nHost: a\r\n\r\n"));
    EXPECT_EQ(idle.back().ReadResponse(10s).status, 200) << i;
  }
  EXPECT_EQ(HttpOnce(s.port(), "GET", "/livez").status, 200);
}

// Clients that hang up while held by `Prefer: wait` free their places at once: with 8 HTTP
// threads (4 may be held), four abandoned waits on a long analysis (they join its one
// computation) first make a new event
// stream 503, then, once they hang up, the stream is served (within 10 s; the issue saw
// 503 for 63 s after 40 such clients).
TEST(HostileConnections, AbandonedPreferWaitClientsFreeTheirPlaces) {
  Server s({"--http-threads", "8"});  // one worker (Server)
  ASSERT_GT(s.port(), 0);
  // Tens of seconds of numerics: the README's chapter V capture region (cancelled at the end).
  const std::string slow = ReadWholeFile(PKB_TEST_DATA_DIR "/../../examples/chapter5_capture_region.json");
  ASSERT_FALSE(slow.empty());
  const RawResponse first = HttpOnce(s.port(), "POST", "/v1/analyses", slow);
  ASSERT_EQ(first.status, 202) << first.body;
  const std::string location = first.Header("Location");
  auto stream_status = [&] {
    RawConnection sse(s.port());
    sse.Send("GET " + location + "/events HTTP/1.1\r\nHost: a\r\n\r\n");
    // A stream does not end: what arrived within 2 s starts with its status line.
    const std::string got = sse.ReadUntilClosed(2s);
    return got.rfind("HTTP/1.1 ", 0) == 0 ? std::atoi(got.c_str() + 9) : -1;
  };
  {
    std::vector<RawConnection> waiting;
    for (int i = 0; i < 4; ++i) {
      waiting.emplace_back(s.port());
      ASSERT_TRUE(waiting.back().Send("POST /v1/analyses HTTP/1.1\r\nHost: a\r\nPrefer: wait=60\r\n"
                                      "Content-Type: application/json\r\nContent-Length: " +
                                      std::to_string(slow.size()) + "\r\n\r\n" + slow));
    }
    // Once the four hold every place (a probe stream sent earlier would take a place itself
    // and knock a wait out), a stream is refused.
    EXPECT_TRUE(WaitUntil([&] { return Metric(s.port(), "pkbarrier_http_threads_held") >= 4.0; }));
    EXPECT_EQ(Metric(s.port(), "pkbarrier_http_threads_held"), 4.0);
    EXPECT_EQ(stream_status(), 503);
  }  // they hang up
  int status = 0;
  for (const auto until = Clock::now() + 10s; Clock::now() < until && status != 200;) {
    status = stream_status();
    if (status != 200) std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(status, 200);
  HttpOnce(s.port(), "POST", location + ":cancel");
}

// 100 requests in one write, the last with Connection: close, are all answered, in order.
TEST(HostileConnections, PipelinedRequestsAreAllAnswered) {
  Server s;
  ASSERT_GT(s.port(), 0);
  const std::string result = s.CachedResultPath();
  std::string requests;
  for (int i = 0; i < 99; ++i) {
    requests += (i % 2 ? "GET " + result : std::string("GET /livez")) + " HTTP/1.1\r\nHost: a\r\nX-Request-Id: r" +
                std::to_string(i) + "\r\n\r\n";
  }
  requests += "GET /readyz HTTP/1.1\r\nHost: a\r\nX-Request-Id: r99\r\nConnection: close\r\n\r\n";
  RawConnection c(s.port());
  ASSERT_TRUE(c.Send(requests));
  const std::vector<RawResponse> got = ParseResponses(c.ReadUntilClosed(60s));
  ASSERT_EQ(got.size(), 100u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].status, 200) << i;
    EXPECT_EQ(got[i].Header("X-Request-Id"), "r" + std::to_string(i));
  }
}

// A second server on a port in use exits 4 at once, saying why; the first keeps serving.
TEST(HostileConnections, ASecondServerOnAPortInUseExits4WithAMessage) {
  Server first;
  ASSERT_GT(first.port(), 0);
  ServeProcess second(Binary());
  ASSERT_TRUE(second.Start({"serve", "--host", "127.0.0.1", "--port", std::to_string(first.port())}));
  ASSERT_TRUE(second.Exited(30s)) << "the second server is still running";
  ASSERT_TRUE(WIFEXITED(second.status()));
  EXPECT_EQ(WEXITSTATUS(second.status()), 4);
  const std::string err = second.Stderr();
  EXPECT_NE(err.find("cannot listen on 127.0.0.1:" + std::to_string(first.port())), std::string::npos) << err;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(HttpOnce(first.port(), "GET", "/readyz").status, 200);
}

}  // namespace
}  // namespace pkbarrier::testing
