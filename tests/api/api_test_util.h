// Helpers the api request tests share (request_test, capture_kinds_test, vv_test):
// parsing a request document through the whole ParseAnalysisRequest path (dump, parse,
// validate, resolve, default Limits), reading the resolved analysis, running it, and
// checking the violations a rejected one reports.
#ifndef PKBARRIER_TESTS_API_API_TEST_UTIL_H_
#define PKBARRIER_TESTS_API_API_TEST_UTIL_H_

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/game_model.h"
#include "pkbarrier/api/validation.h"

namespace pkbarrier::api {

// The smallest request of `kind`: the chapter V game (850 / 780 ft/s, P_K 5/9), every
// other field its default.
inline nlohmann::json MinimalRequest(const std::string& kind) {
  return {{"kind", kind},
          {"game",
           {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}, {"target", {{"pk", 5.0 / 9.0}}}}}};
}

// A run whose cancellation token fired before it started (`run` points at `token`).
struct CancelledRun {
  CancellationToken token;
  RunContext run;
  CancelledRun() {
    token.RequestCancel();
    run.cancel = &token;
  }
  CancelledRun(const CancelledRun&) = delete;
  CancelledRun& operator=(const CancelledRun&) = delete;
};

inline ValidationResult Parse(const nlohmann::json& doc) { return ParseAnalysisRequest(doc.dump(), Limits{}); }

// A parsed request: its fields (the validated request with every default) and the resolved
// analysis they came with.
struct Parsed : AnalysisRequest {
  std::shared_ptr<const ResolvedAnalysis> resolved;
};

// The parsed request; each violation is a test failure (and the test stops: there is no
// resolved analysis to read).
inline Parsed ParseOk(const nlohmann::json& doc) {
  auto r = Parse(doc);
  if (!r.has_value()) {
    for (const Violation& v : r.error()) ADD_FAILURE() << FormatViolation(v);
    throw std::runtime_error("invalid test request");
  }
  Parsed p;
  static_cast<AnalysisRequest&>(p) = r.value()->request();
  p.resolved = r.value();
  return p;
}

// The resolved analysis's canonical form, its resolved CV game (the VV game's end-point
// game for variable velocity) and its documents.
inline nlohmann::json Canonicalize(const Parsed& p) { return p.resolved->canonical(); }
inline const CvGame& ResolveGame(const Parsed& p) { return p.resolved->model().terminal_game(); }
inline nlohmann::json RunAnalysis(const Parsed& p, const RunContext& run) {
  return api::RunAnalysis(*p.resolved, run).document;
}
inline nlohmann::json RunAnalysisWith(const Parsed& p, const RunContext& run, const AnalysisIntermediates& given,
                                      AnalysisIntermediates* produced) {
  return api::RunAnalysisWith(*p.resolved, run, given, produced).document;
}
// The core object a slot holds, or null when it holds another type or nothing.
template <class T, class Slot>
std::shared_ptr<const T> Held(const Slot& slot) {
  const auto* held = std::get_if<std::shared_ptr<const T>>(&slot);
  return held ? *held : nullptr;
}

// The resolved dependency of `p` that fills `slot` (DependenciesOf), as a Parsed.
inline Parsed DependencyOf(const Parsed& p, IntermediateSlot slot) {
  for (const Dependency& d : DependenciesOf(*p.resolved)) {
    if (d.slot != slot) continue;
    Parsed out;
    static_cast<AnalysisRequest&>(out) = d.analysis->request();
    out.resolved = d.analysis;
    return out;
  }
  ADD_FAILURE() << "no dependency in that slot";
  throw std::runtime_error("no dependency");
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
