// Helpers the api request tests share (request_test, capture_kinds_test, vv_test):
// parsing a request document through the whole ParseAnalysisRequest path (dump, parse,
// validate, default Limits) and checking the violations it reports.
#ifndef PKBARRIER_TESTS_API_API_TEST_UTIL_H_
#define PKBARRIER_TESTS_API_API_TEST_UTIL_H_

#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

inline Expected<AnalysisRequest, std::vector<Violation>> Parse(const nlohmann::json& doc) {
  return ParseAnalysisRequest(doc.dump(), Limits{});
}

// The parsed request; each violation is a test failure (and the request is then default).
inline AnalysisRequest ParseOk(const nlohmann::json& doc) {
  auto r = Parse(doc);
  if (!r.has_value()) {
    for (const Violation& v : r.error()) ADD_FAILURE() << FormatViolation(v);
    return {};
  }
  return r.value();
}

// The violations of a body that must be rejected (a test failure if it is accepted).
inline std::vector<Violation> Violations(const std::string& body) {
  auto r = ParseAnalysisRequest(body, Limits{});
  EXPECT_FALSE(r.has_value()) << body.substr(0, 200);
  return r.has_value() ? std::vector<Violation>{} : r.error();
}
inline std::vector<Violation> Violations(const nlohmann::json& doc) { return Violations(doc.dump()); }

// Expects a violation at `field` whose rule contains `rule_part`.
inline ::testing::AssertionResult HasViolation(const std::vector<Violation>& vs, const std::string& field,
                                               const std::string& rule_part) {
  for (const Violation& v : vs) {
    if (v.field == field && v.rule.find(rule_part) != std::string::npos) return ::testing::AssertionSuccess();
  }
  auto failure = ::testing::AssertionFailure() << "no violation at '" << field << "' with rule containing '"
                                               << rule_part << "'; got:";
  for (const Violation& v : vs) failure << "\n  " << FormatViolation(v);
  return failure;
}

// `doc` with the value at JSON Pointer `pointer` set to `value`.
inline nlohmann::json With(nlohmann::json doc, const std::string& pointer, nlohmann::json value) {
  doc[nlohmann::json::json_pointer(pointer)] = std::move(value);
  return doc;
}

}  // namespace pkbarrier::api

#endif  // PKBARRIER_TESTS_API_API_TEST_UTIL_H_
