// The JSON of an operation (AIP-151), as the routes answer it:
//   {"name": "operations/{id}", "done": bool,
//    "metadata": {"state", "progress", "kind", "create_time", "start_time", "end_time",
//                 "result_hash", "request_id"},
//    exactly one of "error" (its RFC 9457 problem, problems::OperationProblem) / "response"
//    (the result document) when done}.
// Pure functions of their arguments: safe from any thread.
#ifndef PKBARRIER_SERVER_ROUTES_OPERATION_JSON_H_
#define PKBARRIER_SERVER_ROUTES_OPERATION_JSON_H_

#include <string>

#include <nlohmann/json.hpp>

#include "operation.h"

namespace pkbarrier::server {

// The operation's JSON text at `snapshot` (the response text is spliced in, not re-parsed).
// Without `with_response` (the listing) a succeeded operation carries no "response": its
// result is at /v1/results/{metadata.result_hash}, so that a page of 1,000 operations is
// 1,000 small documents, not 1,000 results (issue 12: one 280 MB body).
std::string OperationJsonText(const Operation& op, const OperationSnapshot& snapshot, bool with_response = true);
nlohmann::json OperationMetadataJson(const Operation& op, const OperationSnapshot& snapshot);
// RFC 3339 UTC with milliseconds: 2026-12-16T17:26:56.123Z.
std::string FormatTime(WallClock::time_point t);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ROUTES_OPERATION_JSON_H_
