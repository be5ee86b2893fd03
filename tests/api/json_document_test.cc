// ParseJsonDocument: every way untrusted text can fail becomes a Violation.
#include "pkbarrier/api/json_document.h"

#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

namespace pkbarrier::api {
namespace {

// The single violation of a body that must fail to parse.
Violation ParseFailure(const std::string& body, const Limits& limits = {}) {
  auto doc = ParseJsonDocument(body, limits);
  EXPECT_FALSE(doc.has_value()) << body.substr(0, 80);
  if (doc.has_value() || doc.error().empty()) return {"<parsed>", "<parsed>", nullptr};
  EXPECT_EQ(doc.error().size(), 1u);
  return doc.error().front();
}

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(ParseJsonDocument, AcceptsAnObject) {
  auto doc = ParseJsonDocument(R"({"a": [1, 2.5, {"b": null}], "c": "\u00e9"})", {});
  ASSERT_TRUE(doc.has_value());
  EXPECT_EQ(doc.value()["a"][1], 2.5);
  EXPECT_EQ(doc.value()["c"], "\xc3\xa9");
}

TEST(ParseJsonDocument, MalformedTextIsAViolationOfTheDocument) {
  for (const std::string& body : {std::string(""), std::string("   "), std::string(R"({"kind": "endpoints")"),
                                 std::string(R"({"kind": "endpoints"} x)"), std::string(R"({"a": 1,})"),
                                 std::string("{'a': 1}"), std::string(R"({"a": tru})")}) {
    const Violation v = ParseFailure(body);
    EXPECT_EQ(v.field, "") << body;
    EXPECT_TRUE(StartsWith(v.rule, "malformed JSON: ")) << v.rule;
    EXPECT_TRUE(v.value.is_null());
  }
}

// nlohmann stops at a NUL byte as at the end of the input: what follows one would be
// ignored and the part before it analysed. The whole body is refused instead.
TEST(ParseJsonDocument, ANulByteAnywhereRefusesTheWholeBody) {
  using namespace std::string_literals;
  for (const std::string& body : {R"({"kind":"endpoints"})"s + '\0' + R"(,"nu":[1e400]})",
                                  R"({"kind":"endpoints"})"s + '\0', "\0"s + "{}", R"({"a":)"s + '\0' + "1}"}) {
    const Violation v = ParseFailure(body);
    EXPECT_EQ(v.field, "");
    EXPECT_TRUE(StartsWith(v.rule, "malformed JSON: a NUL byte at offset ")) << v.rule;
  }
}

TEST(ParseJsonDocument, MessagesDoNotCarryNlohmannPrefixes) {
  const Violation v = ParseFailure("{");
  EXPECT_EQ(v.rule.find("[json.exception"), std::string::npos) << v.rule;
}

TEST(ParseJsonDocument, NumberOverflowIsAViolation) {
  const Violation v = ParseFailure(R"({"game": {"altitude_ft": 1e400}})");
  EXPECT_EQ(v.field, "");
  EXPECT_TRUE(StartsWith(v.rule, "number out of range: ")) << v.rule;
  EXPECT_NE(v.rule.find("1e400"), std::string::npos) << v.rule;
}

TEST(ParseJsonDocument, InvalidUtf8IsAViolationAndTheRuleIsPrintable) {
  for (const std::string& body : {std::string("{\"a\": \"\xff\xfe\"}"), std::string("{\"a\": \"\xc3\"}"),
                                 std::string("\xff")}) {
    const Violation v = ParseFailure(body);
    EXPECT_TRUE(StartsWith(v.rule, "malformed JSON: ")) << v.rule;
    for (char c : v.rule) EXPECT_LT(static_cast<unsigned char>(c), 0x80) << v.rule;
  }
}

TEST(ParseJsonDocument, DuplicateKeysAreViolationsWithTheirPointers) {
  auto doc = ParseJsonDocument(
      R"({"kind": "endpoints", "game": {"pursuer": {"speed_ft_s": 1, "speed_ft_s": 2}}, "kind": "x",
          "list": [{"a/b": 1, "a/b": 2}]})",
      {});
  ASSERT_FALSE(doc.has_value());
  ASSERT_EQ(doc.error().size(), 3u);
  EXPECT_EQ(doc.error()[0].field, "/game/pursuer/speed_ft_s");
  EXPECT_EQ(doc.error()[1].field, "/kind");
  EXPECT_EQ(doc.error()[2].field, "/list/0/a~1b");  // RFC 6901 escaping
  for (const Violation& v : doc.error()) EXPECT_TRUE(StartsWith(v.rule, "duplicate key")) << v.rule;
}

// Found by a 10-minute fuzzing run (issue 12): a body that repeats keys gave 130
// violations, past the cap every other path keeps. The seed is
// tests/fuzz/corpus/invalid_violation_cap_130.json, in the repo (source: the issue's reference set, reference/fuzz/violation-cap-130.json).
TEST(ParseJsonDocument, DuplicateKeysGoThroughTheViolationCap) {
  std::ifstream in(std::string(PKB_TEST_DATA_DIR) + "/../fuzz/corpus/invalid_violation_cap_130.json", std::ios::binary);
  ASSERT_TRUE(in) << "the fuzz seed is missing";
  const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto doc = ParseJsonDocument(body, {});
  ASSERT_FALSE(doc.has_value());
  ASSERT_EQ(doc.error().size(), kMaxViolations + 1);
  EXPECT_EQ(doc.error().back().field, "");
  EXPECT_EQ(doc.error().back().rule, "30 more violations not listed");
  // Any number of duplicates: still the cap.
  std::string many = "{\"a\": 0";
  for (int i = 0; i < 5000; ++i) many += ", \"a\": 0";
  many += "}";
  const auto capped = ParseJsonDocument(many, {});
  ASSERT_FALSE(capped.has_value());
  EXPECT_EQ(capped.error().size(), kMaxViolations + 1);
  EXPECT_EQ(capped.error().back().rule, "4900 more violations not listed");
}

TEST(ParseJsonDocument, SameKeyInDifferentObjectsIsFine) {
  EXPECT_TRUE(ParseJsonDocument(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})", {}).has_value());
}

TEST(ParseJsonDocument, NestingDeeperThanTheLimitIsRejectedAtItsPointer) {
  const std::string deep = std::string(1000, '[') + std::string(1000, ']');
  const Violation v = ParseFailure(deep);
  std::string pointer;
  for (int i = 0; i < 32; ++i) pointer += "/0";  // the 33rd array
  EXPECT_EQ(v.field, pointer);
  EXPECT_TRUE(StartsWith(v.rule, "nesting deeper than 32")) << v.rule;

  const std::string ok = std::string(32, '[') + std::string(32, ']');
  EXPECT_TRUE(ParseJsonDocument(ok, {}).has_value());
  const Violation in_object = ParseFailure(R"({"nu": )" + std::string(40, '[') + std::string(40, ']') + "}");
  EXPECT_EQ(in_object.field.rfind("/nu/0", 0), 0u) << in_object.field;
}

TEST(ParseJsonDocument, DepthLimitIsAParameter) {
  Limits limits;
  limits.max_depth = 2;
  EXPECT_TRUE(ParseJsonDocument(R"({"a": [1]})", limits).has_value());
  EXPECT_EQ(ParseFailure(R"({"a": [[1]]})", limits).field, "/a/0");
}

TEST(ParseJsonDocument, BodyOverTheSizeLimitIsRejectedBeforeParsing) {
  Limits limits;
  limits.max_body_bytes = 16;
  const std::string body = R"({"kind": "endpoints"})";  // 21 bytes
  const Violation v = ParseFailure(body, limits);
  EXPECT_EQ(v.field, "");
  EXPECT_TRUE(StartsWith(v.rule, "request body is too large")) << v.rule;
  EXPECT_EQ(v.value, 21);
  limits.max_body_bytes = body.size();
  EXPECT_TRUE(ParseJsonDocument(body, limits).has_value());
  EXPECT_EQ(Limits{}.max_body_bytes, 1u << 20);  // the CLI's limit: 1 MiB
}

}  // namespace
}  // namespace pkbarrier::api
