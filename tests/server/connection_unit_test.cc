// Unit tests of the pieces behind issue 12 (no sockets): request framing, the Prefer
// header, resource ids, the cache's reader look-up, and which computations can be joined.
#include <gtest/gtest.h>

#include "operation.h"
#include "pkbarrier/api/validation.h"
#include "request_head.h"
#include "resource_ids.h"
#include "result_cache.h"
#include "routes/prefer.h"

namespace pkbarrier::server {
namespace {

RequestFrame Frame(const std::string& bytes, HeadLimits limits = {}) { return FrameRequest(bytes, limits); }

TEST(FrameRequest, FindsTheHeadAndTheBodyLength) {
  const std::string head = "POST /v1/analyses HTTP/1.1\r\nHost: a\r\nContent-Length: 5\r\n\r\n";
  const RequestFrame f = Frame(head + "{...}GET / HTTP/1.1\r\n");
  ASSERT_EQ(f.status, RequestFrame::Status::kComplete);
  EXPECT_EQ(f.head_bytes, head.size());
  EXPECT_EQ(f.body_bytes, 5u);
  EXPECT_EQ(f.framed_bytes(), head.size() + 5);
  EXPECT_FALSE(f.close_after);
  EXPECT_EQ(f.method, "POST");
  EXPECT_EQ(f.target, "/v1/analyses");
  // No Content-Length: no body (RFC 9112 §6.3).
  EXPECT_EQ(Frame("POST /x HTTP/1.1\r\nHost: a\r\n\r\n").body_bytes, 0u);
  EXPECT_EQ(Frame("POST /x HTTP/1.1\r\nHost: a\r\nContent-Length: 7, 7\r\n\r\n").body_bytes, 7u);
}

TEST(FrameRequest, AHeadThatHasNotEndedIsIncompleteUntilALimit) {
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nHost: a\r\n").status, RequestFrame::Status::kIncomplete);
  EXPECT_EQ(Frame("GET / HT").status, RequestFrame::Status::kIncomplete);
  HeadLimits small;
  small.max_head_bytes = 64;
  const RequestFrame big = Frame("GET / HTTP/1.1\r\n" + std::string(100, 'x'), small);
  EXPECT_EQ(big.error, HeadError::kHeadTooLarge);
  EXPECT_EQ(Frame(std::string(9000, 'a')).error, HeadError::kRequestLineTooLong);
  // Scanning resumes where it stopped: the same answer as a whole parse.
  const std::string whole = "GET / HTTP/1.1\r\nHost: a\r\n\r\n";
  EXPECT_EQ(FrameRequest(whole, {}, whole.size() - 1).head_bytes, whole.size());
}

TEST(FrameRequest, RefusesWhatHttplibWouldMisreadOrAnswerWrongly) {
  EXPECT_EQ(Frame("BREW /pot HTTP/1.1\r\n\r\n").error, HeadError::kUnknownMethod);
  EXPECT_EQ(Frame("GET / HTTP/2.0\r\n\r\n").error, HeadError::kVersionNotSupported);
  EXPECT_EQ(Frame("GET /\r\n\r\n").error, HeadError::kMalformedRequestLine);
  EXPECT_EQ(Frame("GET / HTTP/1.1\nHost: a\n\n").error, HeadError::kBareLineFeed);
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nA: b\r\n c\r\n\r\n").error, HeadError::kObsoleteLineFolding);
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nA : b\r\n\r\n").error, HeadError::kMalformedHeaderField);
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\n").error,
            HeadError::kBadContentLength);
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nContent-Length: 0x10\r\n\r\n").error, HeadError::kBadContentLength);
  HeadLimits few;
  few.max_header_fields = 2;
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\n\r\n", few).error, HeadError::kTooManyHeaderFields);
}

TEST(FrameRequest, UnreadBodiesExpectationsAndConnectionClose) {
  HeadLimits limits;
  limits.max_body_bytes = 10;
  const RequestFrame over = Frame("POST / HTTP/1.1\r\nContent-Length: 11\r\n\r\n", limits);
  EXPECT_TRUE(over.body_unread);
  EXPECT_TRUE(over.close_after);
  EXPECT_EQ(over.framed_bytes(), over.head_bytes);
  EXPECT_TRUE(Frame("POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n").body_unread);
  const std::string expect = "Expect: 100-Continue\r\n";
  const RequestFrame e = Frame("POST / HTTP/1.1\r\nHost: a\r\n" + expect + "Content-Length: 1\r\n\r\n");
  EXPECT_TRUE(e.expects_continue);
  EXPECT_EQ(e.expect_begin, std::string("POST / HTTP/1.1\r\nHost: a\r\n").size());
  EXPECT_EQ(e.expect_bytes, expect.size());
  EXPECT_TRUE(Frame("GET / HTTP/1.1\r\nConnection: keep-alive, Close\r\n\r\n").close_after);
  EXPECT_TRUE(Frame("GET / HTTP/1.0\r\n\r\n").close_after);
  EXPECT_FALSE(Frame("GET / HTTP/1.0\r\nConnection: keep-alive\r\n\r\n").close_after);
  EXPECT_EQ(LeadingEmptyLines("\r\n\r\nGET"), 4u);
}

TEST(Prefer, TokensAreCaseInsensitiveValuesMayBeQuotedAndTheFirstCounts) {
  const auto p = ParsePreferences({R"(respond-async, WAIT="10";x=1)", "wait=20, return=minimal"});
  EXPECT_EQ(p.at("wait"), "10");
  EXPECT_EQ(p.at("respond-async"), "");
  EXPECT_EQ(p.at("return"), "minimal");
  EXPECT_EQ(PreferredWait({"wait=100000"}, 60)->applied, "wait=60");
  EXPECT_EQ(PreferredWait({"Wait = 1.5"}, 60)->seconds, 1.5);
  EXPECT_FALSE(PreferredWait({"wait=soon"}, 60));
  EXPECT_FALSE(PreferredWait({"wait=-1"}, 60));
  EXPECT_FALSE(PreferredWait({"handling=strict"}, 60));
  EXPECT_EQ(ParsePreferences({R"(a="x,y", b)"}).at("a"), "x,y");
}

TEST(ResourceIds, CarryTheStartOfTheirRun) {
  const std::string id = NewResourceId();
  EXPECT_EQ(id.size(), 28u);
  EXPECT_EQ(*RunStartOf(id), RunStart());
  EXPECT_FALSE(FromAnotherRun(id));
  EXPECT_TRUE(FromAnotherRun("000000000001" + id.substr(12)));
  EXPECT_FALSE(RunStartOf("not-an-id"));
  EXPECT_FALSE(FromAnotherRun("ABCDEF000001" + id.substr(12)));  // upper case: not an id
  EXPECT_NE(NewResourceId(), id);
}

TEST(LruResultCache, AReaderKeepsAResultRecentWithoutCountingAHit) {
  LruResultCache cache(10);
  auto entry = [](std::string body) { return std::make_shared<CachedResult>(CachedResult{std::move(body), Status::kOk, "", {}}); };
  cache.Put("a", entry("aaaa"));
  cache.Put("b", entry("bbbb"));
  ASSERT_TRUE(cache.Read("a"));  // a is now the most recent
  cache.Put("c", entry("cccc"));
  EXPECT_TRUE(cache.Peek("a"));
  EXPECT_FALSE(cache.Peek("b"));
  EXPECT_EQ(cache.Hits() + cache.Misses(), 0u);
}

TEST(Computation, ADoneOrCancelledComputationIsNotJoined) {
  auto analysis = api::ParseAnalysisRequest(
      R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}}})", {});
  ASSERT_TRUE(analysis);
  auto failed = std::make_shared<Computation>("a", analysis.value(), "");
  ASSERT_TRUE(failed->TryAttach());
  failed->Fail({OperationError::Reason::kInternal, 0.0, {}});
  EXPECT_FALSE(failed->TryAttach());  // a new submission starts a new computation
  auto shared = std::make_shared<Computation>("b", analysis.value(), "");
  ASSERT_TRUE(shared->TryAttach());
  ASSERT_TRUE(shared->TryAttach());  // a second operation joins
  Operation first("1", 1, shared, ""), second("2", 2, shared, "");
  EXPECT_FALSE(first.Cancel().computation_stopped);
  EXPECT_FALSE(shared->cancel_token().IsCancelled());
  EXPECT_TRUE(second.Cancel().computation_stopped);
  EXPECT_TRUE(shared->cancel_token().IsCancelled());
  EXPECT_FALSE(shared->TryAttach());
  EXPECT_FALSE(first.Cancel().cancelled);  // already done
}

}  // namespace
}  // namespace pkbarrier::server
