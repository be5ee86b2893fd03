// HTTP/1.1 as the connection reactor and the hooks speak it (issue 12), over plain sockets
// (tests/support/raw_http.h): pipelining, a body-less POST, Host, methods, OPTIONS, the
// limits of a head, Expect: 100-continue, a NUL in a body, and the access log's duration
// and size. Margins are wide: these assert behaviour, not latency.
#include <algorithm>

#include "support/raw_http.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

using testing::HttpOnce;
using testing::ParseResponses;
using testing::RawConnection;
using testing::RawResponse;

constexpr auto kWait = std::chrono::seconds(5);

// Three requests in one write are answered in order on the same connection.
TEST(Protocol, PipelinedRequestsAreAllAnsweredInOrder) {
  TestServer s;
  RawConnection c(s.port());
  ASSERT_TRUE(c.Send("GET /livez HTTP/1.1\r\nHost: a\r\n\r\n"
                     "GET /v1/operations/nope HTTP/1.1\r\nHost: a\r\n\r\n"
                     "POST /v1/analyses HTTP/1.1\r\nHost: a\r\nContent-Type: application/json\r\nContent-Length: " +
                     std::to_string(std::string(kEndpoints).size()) + "\r\nPrefer: wait=20\r\n\r\n" + kEndpoints +
                     "GET /readyz HTTP/1.1\r\nHost: a\r\nConnection: close\r\n\r\n"));
  const std::vector<RawResponse> got = ParseResponses(c.ReadUntilClosed(std::chrono::seconds(30)));
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].status, 200);
  EXPECT_EQ(got[0].body, R"({"status":"ok"})");
  EXPECT_EQ(got[1].status, 404);
  EXPECT_EQ(got[2].status, 200);
  EXPECT_EQ(json::parse(got[2].body)["kind"], "endpoints");
  EXPECT_EQ(got[3].status, 200);
  EXPECT_EQ(got[3].Header("Connection"), "close");
}

// A POST without Content-Length has an empty body (RFC 9112 §6.3): :cancel answers at
// once, not after a read timeout with a generic 400.
TEST(Protocol, APostWithoutABodyOrContentLengthIsAnsweredAtOnce) {
  TestServer s({}, SlowAnalysis(5000));
  auto client = s.Client();
  auto r = PostJson(client, "/v1/analyses", kEndpoints);
  ASSERT_EQ(r->status, 202);
  const std::string location = r->get_header_value("Location");
  RawConnection c(s.port());
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(c.Send("POST " + location + ":cancel HTTP/1.1\r\nHost: a\r\n\r\n"));
  const RawResponse cancel = c.ReadResponse(kWait);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, kWait);
  ASSERT_EQ(cancel.status, 200) << cancel.head << cancel.body;
  EXPECT_EQ(json::parse(cancel.body)["metadata"]["state"], "cancelled");
  // The connection stays usable.
  ASSERT_TRUE(c.Send("GET /livez HTTP/1.1\r\nHost: a\r\n\r\n"));
  EXPECT_EQ(c.ReadResponse(kWait).status, 200);
}

TEST(Protocol, AnHttp11RequestNeedsExactlyOneHost) {
  TestServer s;
  for (const std::string& head : {std::string("GET /livez HTTP/1.1\r\n\r\n"),
                                  std::string("GET /livez HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n")}) {
    RawConnection c(s.port());
    ASSERT_TRUE(c.Send(head));
    const RawResponse r = c.ReadResponse(kWait);
    EXPECT_EQ(r.status, 400) << head;
    EXPECT_EQ(json::parse(r.body)["type"], "https://pkbarrier.dev/problems/bad-host");
  }
  // HTTP/1.0 does not need one.
  RawConnection c(s.port());
  ASSERT_TRUE(c.Send("GET /livez HTTP/1.0\r\n\r\n"));
  EXPECT_EQ(c.ReadResponse(kWait).status, 200);
}

TEST(Protocol, MethodsAreAnswered501405Or404AndOptionsOnlyWhereARouteIs) {
  TestServer s;
  auto send = [&](const std::string& request_line) {
    RawConnection c(s.port());
    c.Send(request_line + "\r\nHost: a\r\nContent-Length: 0\r\n\r\n");
    return c.ReadResponse(kWait);
  };
  const RawResponse unknown = send("BREW /v1/analyses HTTP/1.1");
  EXPECT_EQ(unknown.status, 501);
  EXPECT_EQ(unknown.Header("Content-Type"), "application/problem+json");
  EXPECT_EQ(json::parse(unknown.body)["type"], "https://pkbarrier.dev/problems/not-implemented");
  for (const char* method : {"PUT", "DELETE", "PATCH", "TRACE"}) {
    const RawResponse r = send(std::string(method) + " /v1/analyses HTTP/1.1");
    EXPECT_EQ(r.status, 405) << method;
    EXPECT_EQ(r.Header("Allow"), "POST, OPTIONS") << method;
  }
  EXPECT_EQ(send("DELETE /v2/nothing HTTP/1.1").status, 404);
  EXPECT_EQ(send("OPTIONS /v2/nothing HTTP/1.1").status, 404);
  const RawResponse preflight = send("OPTIONS /v1/results/abc HTTP/1.1");
  EXPECT_EQ(preflight.status, 204);
  EXPECT_EQ(preflight.Header("Allow"), "GET, HEAD, OPTIONS");
  EXPECT_EQ(send("OPTIONS * HTTP/1.1").status, 204);
  EXPECT_EQ(send("GET /livez HTTP/2.0").status, 505);
}

TEST(Protocol, AMalformedHeadIs400AndClosesTheConnection) {
  TestServer s;
  for (const std::string& head :
       {std::string("GET /livez HTTP/1.1\nHost: a\n\n"), std::string("GET /livez HTTP/1.1\r\nHost : a\r\n\r\n"),
        std::string("GET /livez HTTP/1.1\r\nHost: a\r\n folded\r\n\r\n"),
        std::string("GET  /livez HTTP/1.1\r\nHost: a\r\n\r\n"),
        std::string("POST /v1/analyses HTTP/1.1\r\nHost: a\r\nContent-Length: 5\r\nContent-Length: 6\r\n\r\n"),
        std::string("POST /v1/analyses HTTP/1.1\r\nHost: a\r\nContent-Length: -1\r\n\r\n")}) {
    RawConnection c(s.port());
    ASSERT_TRUE(c.Send(head));
    const RawResponse r = c.ReadResponse(kWait);
    EXPECT_EQ(r.status, 400) << head;
    EXPECT_EQ(r.Header("Connection"), "close") << head;
    EXPECT_TRUE(c.WaitClosed(kWait)) << head;
  }
}

// The head is refused by its size before it is read on: 20,000 header fields (400 kB)
// are answered 431 after the first 64 KiB, 101 fields too; a 9 kB request line 414.
// (tests/hostile sends 1,000,000 fields to a real process and watches its memory.)
TEST(Protocol, AHugeHeadIsRefusedWithoutBeingRead) {
  TestServer s;
  {
    RawConnection c(s.port());
    std::string head = "GET /livez HTTP/1.1\r\nHost: a\r\n";
    for (int i = 0; i < 20000; ++i) head += "X-Filler-" + std::to_string(i) + ": y\r\n";
    c.Send(head);  // may fail part-way: the server stops reading
    const RawResponse r = c.ReadResponse(kWait);
    EXPECT_EQ(r.status, 431);
    EXPECT_EQ(json::parse(r.body)["type"], "https://pkbarrier.dev/problems/headers-too-large");
  }
  {
    RawConnection c(s.port());
    std::string head = "GET /livez HTTP/1.1\r\nHost: a\r\n";
    for (int i = 0; i < 101; ++i) head += "X-" + std::to_string(i) + ": y\r\n";
    c.Send(head + "\r\n");
    EXPECT_EQ(c.ReadResponse(kWait).status, 431);  // more than 100 fields
  }
  {
    RawConnection c(s.port());
    c.Send("GET /" + std::string(9000, 'a') + " HTTP/1.1\r\nHost: a\r\n\r\n");
    EXPECT_EQ(c.ReadResponse(kWait).status, 414);
  }
  EXPECT_EQ(HttpOnce(s.port(), "GET", "/livez").status, 200);
}

// The reactor answers Expect: 100-continue itself, once, and then reads the body.
TEST(Protocol, ExpectContinueIsAnsweredOnce) {
  TestServer s;
  RawConnection c(s.port());
  const std::string body = kEndpoints;
  ASSERT_TRUE(c.Send("POST /v1/analyses HTTP/1.1\r\nHost: a\r\nContent-Type: application/json\r\nPrefer: wait=20\r\n"
                     "Expect: 100-continue\r\nContent-Length: " +
                     std::to_string(body.size()) + "\r\n\r\n"));
  EXPECT_EQ(c.ReadResponse(kWait).status, 100);
  ASSERT_TRUE(c.Send(body));
  const RawResponse r = c.ReadResponse(std::chrono::seconds(30));
  EXPECT_EQ(r.status, 200) << r.body;
}

// nlohmann stops at a NUL: the request must be refused, not analysed up to it.
TEST(Protocol, ABodyWithANulByteIsRefused) {
  TestServer s;
  std::string body = kEndpoints;
  body += std::string(1, '\0') + "garbage";
  const RawResponse r = HttpOnce(s.port(), "POST", "/v1/analyses", body);
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("NUL byte"), std::string::npos) << r.body;
}

// Every access log line has the time from the request's first byte and the bytes sent.
TEST(Protocol, AccessLogLinesHaveDurationAndResponseSize) {
  TestServer s;
  auto c = s.Client();
  ASSERT_EQ(PostJson(c, "/v1/analyses", kEndpoints, {{"Prefer", "wait=20"}})->status, 200);
  ASSERT_EQ(c.Get("/v1/operations/nope")->status, 404);
  RawConnection raw(s.port());
  raw.Send("BREW / HTTP/1.1\r\nHost: a\r\n\r\n");  // refused by the reactor: logged the same way
  ASSERT_EQ(raw.ReadResponse(kWait).status, 501);
  std::vector<json> requests;
  for (int i = 0; i < 200 && requests.size() < 3; ++i) {
    requests.clear();
    for (const json& line : s.Log()) {
      if (line.value("event", "") == "http_request") requests.push_back(line);
    }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(requests.size(), 3u);
  for (const json& line : requests) {
    ASSERT_TRUE(line.contains("duration_ms")) << line;
    EXPECT_GE(line["duration_ms"].get<double>(), 0.0) << line;
    EXPECT_GT(line["response_bytes"].get<double>(), 100.0) << line;
  }
  // Lines are written after their answers, each request here on its own connection (so
  // its own thread): they may come in any order.
  const auto brew = std::find_if(requests.begin(), requests.end(), [](const json& l) { return l["method"] == "BREW"; });
  ASSERT_NE(brew, requests.end());
  EXPECT_EQ((*brew)["status"], 501);
}

}  // namespace
}  // namespace pkbarrier::server
