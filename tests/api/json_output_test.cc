// Finite-number guards of the writers, violation formatting, problem documents.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(FiniteNumber, RefusesNaNAndInfinities) {
  EXPECT_EQ(FiniteNumber(1.5, "x"), 1.5);
  EXPECT_THROW(FiniteNumber(kNaN, "x"), NonFiniteNumberError);
  EXPECT_THROW(FiniteNumber(kInf, "x"), NonFiniteNumberError);
  EXPECT_THROW(FiniteNumber(-kInf, "x"), NonFiniteNumberError);
  EXPECT_THROW(FiniteArray(Eigen::Vector4d(0, 1, kNaN, 3), "lambda"), NonFiniteNumberError);
  try {
    FiniteNumber(kNaN, "x_ds.p_ft");
    FAIL() << "no throw";
  } catch (const NonFiniteNumberError& e) {
    EXPECT_EQ(e.pointer(), "x_ds.p_ft");
  }
}

TEST(DumpJson, RefusesANestedNaNAndNamesItsPointer) {
  json doc = {{"a", {1.0, kNaN}}, {"b", "text"}};
  // Without the guard nlohmann writes null silently: this is what the guard prevents.
  EXPECT_EQ(doc.dump(), R"({"a":[1.0,null],"b":"text"})");
  try {
    DumpJson(doc);
    FAIL() << "no throw";
  } catch (const NonFiniteNumberError& e) {
    EXPECT_EQ(e.pointer(), "/a/1");
  }
  json inf = {{"deep", {{"x/y", {{"z", kInf}}}}}};
  try {
    RequireFinite(inf);
    FAIL() << "no throw";
  } catch (const NonFiniteNumberError& e) {
    EXPECT_EQ(e.pointer(), "/deep/x~1y/z");
  }
  EXPECT_THROW(DumpJson(json(kNaN)), InternalError);  // NonFiniteNumberError is an InternalError
}

TEST(DumpJson, WritesFiniteDocumentsWithTwoSpaceIndent) {
  const json doc = {{"a", 1}, {"b", {0.5, -2}}};
  EXPECT_EQ(DumpJson(doc), "{\n  \"a\": 1,\n  \"b\": [\n    0.5,\n    -2\n  ]\n}");
  EXPECT_EQ(DumpJson(doc, -1), R"({"a":1,"b":[0.5,-2]})");
  // Invalid UTF-8 in a string is replaced, not thrown.
  EXPECT_NO_THROW(DumpJson(json("\xff")));
}

TEST(FormatViolation, NamesFieldRuleAndValue) {
  EXPECT_EQ(FormatViolation({"/game/pursuer/speed_ft_s", "must be a finite number > 0", -850}),
            "/game/pursuer/speed_ft_s: must be a finite number > 0 (got -850)");
  EXPECT_EQ(FormatViolation({"/kind", "is required", nullptr}), "/kind: is required");
  EXPECT_EQ(FormatViolation({"", "malformed JSON: x", nullptr}), "(document): malformed JSON: x");
  const std::string long_value(500, 'a');
  EXPECT_LT(FormatViolation({"/x", "r", long_value}).size(), 120u);
}

TEST(AppendPointer, EscapesPerRfc6901) {
  EXPECT_EQ(AppendPointer("", "a"), "/a");
  EXPECT_EQ(AppendPointer("/a", "b/c~d"), "/a/b~1c~0d");
}

TEST(ValidationProblem, IsAnRfc9457Document) {
  const json p = ValidationProblem({{"/game/pursuer/speed_ft_s", "must be a finite number > 0", -850},
                                    {"/kind", "is required", nullptr}});
  EXPECT_EQ(p["type"], "https://pkbarrier.dev/problems/validation");
  EXPECT_EQ(p["title"], "Invalid request");
  EXPECT_EQ(p["status"], 400);
  EXPECT_NE(p["detail"].get<std::string>().find("2 violations"), std::string::npos);
  ASSERT_EQ(p["errors"].size(), 2u);
  EXPECT_EQ(p["errors"][0], json({{"field", "/game/pursuer/speed_ft_s"},
                                  {"rule", "must be a finite number > 0"},
                                  {"value", -850}}));
  EXPECT_TRUE(p["errors"][1]["value"].is_null());
  EXPECT_EQ(ValidationProblem({}, 422)["status"], 422);
  const json internal = InternalProblem("boom");
  EXPECT_EQ(internal["status"], 500);
  EXPECT_EQ(internal["type"], "https://pkbarrier.dev/problems/internal");
}

}  // namespace
}  // namespace pkbarrier::api
