// libFuzzer target over request parsing and validation (built and run by tools/fuzz.sh).
//
// For any byte string, ParseAnalysisRequest with the default Limits must return either a
// request or violations — never crash, hang, leak, trip ASan/UBSan or throw. On top of
// "no crash" it checks the contract's promises (api/README.md, request.h):
//  - an accepted request canonicalises, and its canonical form re-parses to a request with
//    the same canonical form (the canonical form is the cache key: it must be a fixed point);
//  - a rejected body gives 1..101 violations, and both the RFC 9457 problem document and
//    every formatted violation serialise (valid UTF-8, no NaN) the way the CLI and the
//    server write them.
// RunAnalysis is deliberately not called: it runs the numerics (seconds per input).
//
// Seeds: tests/fuzz/corpus. invalid_violation_cap_130.json is the input of issue 12's
// 10-minute run that broke the 1..101 promise (130 duplicate-key violations), copied into
// the repo from the reference set (reference/fuzz/violation-cap-130.json).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/api/violation.h"

namespace {

[[noreturn]] void Fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "request_fuzzer: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using pkbarrier::api::Limits;
  using pkbarrier::api::ParseAnalysisRequest;
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  const Limits limits;  // the CLI's defaults: 1 MiB, depth 32

  auto request = ParseAnalysisRequest(body, limits);
  if (request.has_value()) {
    const nlohmann::json& canonical = request.value()->canonical();
    const std::string text = canonical.dump();
    auto again = ParseAnalysisRequest(text, limits);
    if (!again.has_value()) {
      Fail("the canonical form of an accepted request is rejected",
           text + "\nfirst violation: " + pkbarrier::api::FormatViolation(again.error().front()));
    }
    const nlohmann::json& canonical_again = again.value()->canonical();
    if (canonical_again != canonical) {
      Fail("the canonical form is not a fixed point", text + "\n" + canonical_again.dump());
    }
    if (again.value()->hash() != request.value()->hash()) Fail("the canonical form has another hash", text);
    return 0;
  }

  const auto& violations = request.error();
  if (violations.empty() || violations.size() > 101) {
    Fail("a rejected body must give 1..101 violations", std::to_string(violations.size()));
  }
  // dump() throws on invalid UTF-8: an uncaught exception is a crash libFuzzer reports.
  (void)pkbarrier::api::ValidationProblem(violations).dump();
  for (const auto& violation : violations) {
    (void)nlohmann::json(pkbarrier::api::FormatViolation(violation)).dump();
  }
  return 0;
}
