// Access tokens (access_tokens.h; issue 13, "who may do what"): the tokens' format and its
// errors, the Bearer field, the loopback rule; and over a real server: 401 without or with
// an unknown token (with WWW-Authenticate), 403 without the scope an endpoint needs, the
// public endpoints, cancel by the submitting token only, and no token text in the log.
#include <string>

#include "access_tokens.h"
#include "pkbarrier/api/digest.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

const char kAlice[] = "alice-token-0123456789";          // read,submit
const char kBob[] = "bob-token-9876543210xyz";           // read,submit
const char kReader[] = "reader-token-abcdefghij";        // read
const char kSubmitter[] = "submitter-token-klmnopqr";    // submit
const char kTokensText[] =
    "# who may do what\n"
    "read,submit alice-token-0123456789\n"
    "\n"
    "  read,submit   bob-token-9876543210xyz  \n"
    "read reader-token-abcdefghij\n"
    "submit submitter-token-klmnopqr\n";

AccessTokens Tokens() {
  auto tokens = AccessTokens::Parse(kTokensText, "test", false);
  EXPECT_TRUE(tokens) << tokens.error();
  return tokens ? tokens.value() : AccessTokens();
}

httplib::Headers Bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

std::string ParseError(const std::string& text, bool semicolons = false) {
  auto tokens = AccessTokens::Parse(text, "SRC", semicolons);
  return tokens ? std::string("(parsed)") : tokens.error();
}

TEST(AccessTokens, ReadsScopesSkipsCommentsAndGivesEachTokenAnOwnerId) {
  const AccessTokens tokens = Tokens();
  EXPECT_EQ(tokens.size(), 4u);
  const auto alice = tokens.Find(kAlice);
  ASSERT_TRUE(alice);
  EXPECT_TRUE(alice->read);
  EXPECT_TRUE(alice->submit);
  EXPECT_EQ(alice->owner, api::Sha256Hex(kAlice).substr(0, 12));
  const auto bob = tokens.Find(kBob);
  ASSERT_TRUE(bob);
  EXPECT_NE(bob->owner, alice->owner);
  const auto reader = tokens.Find(kReader);
  ASSERT_TRUE(reader);
  EXPECT_TRUE(reader->Has(Scope::kRead));
  EXPECT_FALSE(reader->Has(Scope::kSubmit));
  const auto submitter = tokens.Find(kSubmitter);
  ASSERT_TRUE(submitter);
  EXPECT_FALSE(submitter->Has(Scope::kRead)) << "submit implies nothing about read";
  EXPECT_TRUE(submitter->Has(Scope::kSubmit));
  EXPECT_FALSE(tokens.Find("alice-token-012345678"));    // a prefix
  EXPECT_FALSE(tokens.Find("alice-token-01234567890"));  // longer
  EXPECT_FALSE(tokens.Find(""));
  EXPECT_TRUE(AccessTokens().empty());
}

TEST(AccessTokens, BadLinesAreErrorsNamingTheLineAndNeverTheToken) {
  EXPECT_EQ(ParseError("# ok\nread short-token\n"), "SRC line 2: the token is shorter than 16 characters");
  EXPECT_EQ(ParseError("read,write secret-token-000000000\n"),
            "SRC line 1: the first field is not a list of scopes (read and submit, comma-separated, then the token)");
  EXPECT_EQ(ParseError("\n\nsecret-token-000000000\n").rfind("SRC line 3: expected `SCOPES TOKEN`", 0), 0u);
  EXPECT_EQ(ParseError("read secret-token-000000000 extra\n").rfind("SRC line 1: expected", 0), 0u);
  EXPECT_EQ(ParseError("secret-token-000000000 read\n").rfind("SRC line 1: the first field", 0), 0u);
  EXPECT_EQ(ParseError("read, secret-token-000000000\n").rfind("SRC line 1: the first field", 0), 0u);
  EXPECT_EQ(ParseError("read secret-token-000000000\nsubmit secret-token-000000000\n"),
            "SRC line 2: the token is listed twice");
  for (const char* text : {"read,write secret-token-000000000", "secret-token-000000000 read",
                                  "read secret-token-000000000 x", "read secret-token-000000000\nsubmit secret-token-000000000"}) {
    EXPECT_EQ(ParseError(text).find("secret-token"), std::string::npos) << ParseError(text);
  }
}

TEST(AccessTokens, TheEnvironmentVariableSeparatesLinesBySemicolonsAndTheFileMustBeReadable) {
  auto tokens = AccessTokens::Parse("read reader-token-abcdefghij;submit submitter-token-klmnopqr", "PKB_TOKENS", true);
  ASSERT_TRUE(tokens) << tokens.error();
  EXPECT_EQ(tokens.value().size(), 2u);
  EXPECT_EQ(ParseError("read reader-token-abcdefghij;read short", true), "SRC line 2: the token is shorter than 16 characters");
  auto unreadable = AccessTokens::Load("/nonexistent/tokens", "");
  ASSERT_FALSE(unreadable);
  EXPECT_EQ(unreadable.error(), "--tokens-file /nonexistent/tokens: cannot be read");
  auto from_env = AccessTokens::Load("", "read,submit alice-token-0123456789\nread reader-token-abcdefghij");
  ASSERT_TRUE(from_env) << from_env.error();
  EXPECT_EQ(from_env.value().size(), 2u);
  auto none = AccessTokens::Load("", "");
  ASSERT_TRUE(none);
  EXPECT_TRUE(none.value().empty());
}

TEST(AccessTokens, BearerFieldAndLoopbackHosts) {
  EXPECT_EQ(BearerToken("Bearer abc"), std::optional<std::string_view>("abc"));
  EXPECT_EQ(BearerToken("bearer  abc "), std::optional<std::string_view>("abc"));
  EXPECT_FALSE(BearerToken("Basic abc"));
  EXPECT_FALSE(BearerToken("Bearer"));
  EXPECT_FALSE(BearerToken("Bearer "));
  EXPECT_FALSE(BearerToken("Bearerabc"));
  EXPECT_FALSE(BearerToken("Bearer a b"));
  EXPECT_FALSE(BearerToken(""));
  for (const char* host : {"127.0.0.1", "127.1.2.3", "::1", "localhost"}) EXPECT_TRUE(IsLoopbackHost(host)) << host;
  for (const char* host : {"0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "example.com", "::ffff:10.0.0.1"}) {
    EXPECT_FALSE(IsLoopbackHost(host)) << host;
  }
}

class AuthTest : public ::testing::Test {
 protected:
  AuthTest() : server_(ServerConfig{}, SlowAnalysis(2000), Tokens()) {}
  // POST /v1/analyses with `token`: the operation's path on 202.
  std::string Submit(const std::string& token, int count) {
    auto c = server_.Client();
    auto r = PostJson(c, "/v1/analyses", Endpoints(count), Bearer(token));
    EXPECT_TRUE(r);
    if (!r) return "";
    EXPECT_EQ(r->status, 202) << r->body;
    return r->get_header_value("Location");
  }
  TestServer server_;
};

TEST_F(AuthTest, WithoutOrWithAnUnknownTokenTheAnswerIs401WithAChallenge) {
  auto c = server_.Client();
  for (const httplib::Headers& headers :
       {httplib::Headers{}, Bearer("wrong-token-0000000000"), httplib::Headers{{"Authorization", "Basic YTpi"}}}) {
    for (const std::string& path :
         {std::string("/v1/operations"), std::string("/metrics"), std::string("/openapi.json"),
          "/v1/results/" + std::string(64, 'a')}) {
      auto r = c.Get(path.c_str(), headers);
      ExpectProblem(r, 401);
      EXPECT_EQ(json::parse(r->body)["type"], "https://pkbarrier.dev/problems/unauthorized") << path;
      EXPECT_EQ(r->get_header_value("WWW-Authenticate").rfind("Bearer realm=\"pkbarrier\"", 0), 0u) << path;
    }
    ExpectProblem(PostJson(c, "/v1/analyses", kEndpoints, headers), 401);
    ExpectProblem(PostJson(c, "/v1/batches", R"({"items":[]})", headers), 401);
  }
  EXPECT_EQ(c.Get("/v1/operations", Bearer("wrong-token-0000000000"))->get_header_value("WWW-Authenticate"),
            "Bearer realm=\"pkbarrier\", error=\"invalid_token\"");
  EXPECT_EQ(server_.service().ListOperations(0, 10).size(), 0u) << "a refused submission ran";
}

TEST_F(AuthTest, ATokenWithoutTheScopeIs403NamingIt) {
  auto c = server_.Client();
  auto post = PostJson(c, "/v1/analyses", kEndpoints, Bearer(kReader));
  ExpectProblem(post, 403);
  json problem = json::parse(post->body);
  EXPECT_EQ(problem["type"], "https://pkbarrier.dev/problems/forbidden");
  EXPECT_EQ(problem["scope"], "submit");
  EXPECT_NE(problem["detail"].get<std::string>().find("submit"), std::string::npos);
  ExpectProblem(PostJson(c, "/v1/batches", R"({"items":[]})", Bearer(kReader)), 403);
  for (const char* path : {"/v1/operations", "/metrics", "/openapi.json"}) {
    auto get = c.Get(path, Bearer(kSubmitter));
    ExpectProblem(get, 403);
    EXPECT_EQ(json::parse(get->body)["scope"], "read") << path;
  }
}

TEST_F(AuthTest, TheRightScopeIsServedAndProbesDashboardAndPreflightsNeedNoToken) {
  auto c = server_.Client();
  const std::string location = Submit(kSubmitter, 21);
  ASSERT_FALSE(location.empty());
  ExpectProblem(c.Get(location.c_str(), Bearer(kSubmitter)), 403);
  auto read = c.Get(location.c_str(), Bearer(kReader));
  ASSERT_TRUE(read);
  EXPECT_EQ(read->status, 200) << read->body;
  EXPECT_EQ(c.Get("/v1/operations", Bearer(kAlice))->status, 200);
  EXPECT_EQ(c.Get("/metrics", Bearer(kReader))->status, 200);
  auto batch = PostJson(c, "/v1/batches", json{{"items", {json::parse(Endpoints(22))}}}.dump(), Bearer(kAlice));
  ASSERT_TRUE(batch);
  EXPECT_EQ(batch->status, 202) << batch->body;
  EXPECT_EQ(c.Get(batch->get_header_value("Location").c_str(), Bearer(kReader))->status, 200);
  for (const char* path : {"/livez", "/readyz", "/", "/web/app.js"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r);
    EXPECT_NE(r->status, 401) << path;
    EXPECT_NE(r->status, 403) << path;
  }
  EXPECT_EQ(c.Get("/livez")->status, 200);
  auto preflight = c.Options("/v1/analyses");
  ASSERT_TRUE(preflight);
  EXPECT_EQ(preflight->status, 204);
  EXPECT_NE(preflight->get_header_value("Access-Control-Allow-Headers").find("Authorization"), std::string::npos);
}

TEST_F(AuthTest, OnlyTheSubmittingTokenMayCancel) {
  auto c = server_.Client();
  const std::string location = Submit(kAlice, 31);
  ASSERT_FALSE(location.empty());
  const std::string cancel = location + ":cancel";
  auto by_bob = c.Post(cancel.c_str(), Bearer(kBob), "", "application/json");
  ExpectProblem(by_bob, 403);
  EXPECT_EQ(json::parse(by_bob->body)["type"], "https://pkbarrier.dev/problems/forbidden");
  ExpectProblem(c.Post(cancel.c_str(), Bearer(kReader), "", "application/json"), 403);  // no submit scope
  auto by_bob_read = c.Get(location.c_str(), Bearer(kBob));  // reading stays allowed to any read token
  ASSERT_TRUE(by_bob_read);
  EXPECT_EQ(by_bob_read->status, 200);
  EXPECT_EQ(json::parse(by_bob_read->body)["metadata"]["state"] != "cancelled", true);
  auto by_alice = c.Post(cancel.c_str(), Bearer(kAlice), "", "application/json");
  ASSERT_TRUE(by_alice);
  EXPECT_EQ(by_alice->status, 200) << by_alice->body;
  EXPECT_EQ(json::parse(by_alice->body)["metadata"]["state"], "cancelled");

  auto batch = PostJson(c, "/v1/batches", json{{"items", {json::parse(Endpoints(32))}}}.dump(), Bearer(kAlice));
  ASSERT_TRUE(batch);
  ASSERT_EQ(batch->status, 202) << batch->body;
  const std::string batch_cancel = batch->get_header_value("Location") + ":cancel";
  ExpectProblem(c.Post(batch_cancel.c_str(), Bearer(kBob), "", "application/json"), 403);
  auto batch_by_alice = c.Post(batch_cancel.c_str(), Bearer(kAlice), "", "application/json");
  ASSERT_TRUE(batch_by_alice);
  EXPECT_EQ(batch_by_alice->status, 200) << batch_by_alice->body;
}

TEST_F(AuthTest, OperationsRecordTheirSubmittersOwnerIdAndNoLogLineHasAToken) {
  const std::string location = Submit(kAlice, 41);
  ASSERT_FALSE(location.empty());
  auto op = server_.service().GetOperation(location.substr(location.rfind('/') + 1));
  ASSERT_TRUE(op);
  EXPECT_EQ(op->owner(), api::Sha256Hex(kAlice).substr(0, 12));
  auto c = server_.Client();
  c.Get("/v1/operations", Bearer("wrong-token-0000000000"));
  c.Get("/metrics", Bearer(kSubmitter));
  c.Post((location + ":cancel").c_str(), Bearer(kBob), "", "application/json");
  const auto lines = server_.Log();
  EXPECT_GT(lines.size(), 3u);
  for (const json& line : lines) {
    const std::string text = line.dump();
    for (const char* token : {kAlice, kBob, kReader, kSubmitter, "wrong-token-0000000000"}) {
      EXPECT_EQ(text.find(token), std::string::npos) << text;
    }
  }
}

// Without tokens nothing changes: no header needed, anyone may cancel.
TEST(AuthOff, WithoutTokensEveryRequestIsServedAndAnyoneMayCancel) {
  TestServer server(ServerConfig{}, SlowAnalysis(2000));
  auto c = server.Client();
  auto r = PostJson(c, "/v1/analyses", Endpoints(51));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202);
  const std::string location = r->get_header_value("Location");
  EXPECT_EQ(server.service().GetOperation(location.substr(location.rfind('/') + 1))->owner(), "");
  EXPECT_EQ(c.Get("/metrics")->status, 200);
  EXPECT_EQ(c.Post((location + ":cancel").c_str(), Bearer("anything-at-all-0000"), "", "application/json")->status, 200);
}

}  // namespace
}  // namespace pkbarrier::server
