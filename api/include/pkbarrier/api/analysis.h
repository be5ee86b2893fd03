// Running a validated analysis request and building its result document (contract v1,
// api/README.md).
#ifndef PKBARRIER_API_ANALYSIS_H_
#define PKBARRIER_API_ANALYSIS_H_

#include <nlohmann/json.hpp>

#include "pkbarrier/run_context.h"
#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

// Runs the core computation for `request` and returns the result document:
// {"schema_version", "code_version", "kind", "status", "message", "request" (canonical),
//  "game" (resolved), ...kind payload}. A numerical method without an answer is a
// result with status != "ok" and a message, never an exception.
//
// Throws InternalError (errors.h) when core throws std::invalid_argument (a request
// that passed validation violated a core precondition: a bug in validation) or when a
// non-finite number would be written. Callers map it to an internal error (CLI exit 3,
// HTTP 500); it is deliberately not a "solver_failure" result, which would blame the
// numerics for a bug and would be cached.
//
// Reentrant: it allocates its own integrators; `run` is borrowed for the call (its
// callbacks run on the calling thread). The returned document passed RequireFinite.
nlohmann::json RunAnalysis(const AnalysisRequest& request, const RunContext& run);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_ANALYSIS_H_
