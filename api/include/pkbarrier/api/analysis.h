// Running a resolved analysis and building its result document (contract v1,
// api/README.md).
#ifndef PKBARRIER_API_ANALYSIS_H_
#define PKBARRIER_API_ANALYSIS_H_

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"
#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/resolved_analysis.h"

namespace pkbarrier::api {

// A result: the typed outcome and the document. `status` and `message` are also the
// document's "status" and "message" members (written from these, never read back).
struct AnalysisResult {
  Status status = Status::kOk;
  std::string message;
  // {"schema_version", "code_version", "kind", "status", "message", "request" (canonical),
  //  "game" (resolved), ...kind payload}; passed RequireFinite.
  nlohmann::json document;
  // Set when the runtime guard ended the run (cost.h RunLimits): its real use passed the
  // budget. The document is then incomplete and is not the request's result: callers
  // report the over-budget problem and keep nothing (neither the document nor the
  // intermediates).
  std::optional<OverBudget> over_budget;
};

// Runs the core computation for `analysis`. A numerical method without an answer is a
// result with status != kOk and a message, never an exception.
//
// Throws InternalError (errors.h) when core throws std::invalid_argument (a request that
// passed validation violated a core precondition: a bug in validation) or when a
// non-finite number would be written. Callers map it to an internal error (CLI exit 3,
// HTTP 500); it is deliberately not a "solver_failure" result, which would blame the
// numerics for a bug and would be cached.
//
// The run is held to `budget` (cost.h RunLimits: core's step limits and the output meter);
// Budget::Unlimited() runs the request as it stands.
//
// Reentrant: it allocates its own integrators; `run` is borrowed for the call (its
// callbacks run on the calling thread).
AnalysisResult RunAnalysis(const ResolvedAnalysis& analysis, const RunContext& run, const Budget& budget = Budget{});

// RunAnalysis that takes the intermediates in `given` instead of computing them (they
// must be the results of DependenciesOf(analysis), or of `analysis` itself for kinds
// endpoints, dispersal and capture_region) and reports in `*produced` (may be null) the
// ones it used or computed. Same document as RunAnalysis, bit for bit.
AnalysisResult RunAnalysisWith(const ResolvedAnalysis& analysis, const RunContext& run,
                               const AnalysisIntermediates& given, AnalysisIntermediates* produced,
                               const Budget& budget = Budget{});

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_ANALYSIS_H_
