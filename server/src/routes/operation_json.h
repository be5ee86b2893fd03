// The JSON of an operation (AIP-151), as the routes answer it:
//   {"name": "operations/{id}", "done": bool,
//    "metadata": {"state", "progress", "kind", "create_time", "start_time", "end_time",
//                 "result_hash", "result_status" (when succeeded), "request_id"},
//    when done, exactly one of "error" (its RFC 9457 problem, problems::OperationProblem)
//    and "response" (the result document)}.
// The result is read from the cache (operations hold only its hash; the cache holds it for
// its first reader, result_cache.h): a succeeded operation whose result the cache no
// longer holds — read once and evicted since, or larger than the whole cache — has,
// instead of "response", the problem problems::ResultEvicted as its "error" (state
// "succeeded"; submitting the request again computes it again). A page of the operation list (kOmitted) carries no
// results: a succeeded operation there has neither "response" nor "error".
// Pure functions of their arguments: safe from any thread.
#ifndef PKBARRIER_SERVER_ROUTES_OPERATION_JSON_H_
#define PKBARRIER_SERVER_ROUTES_OPERATION_JSON_H_

#include <string>

#include <nlohmann/json.hpp>

#include "operation.h"
#include "result_cache.h"

namespace pkbarrier::server {

enum class ResultView { kEmbedded, kOmitted };

// The operation's JSON text at `snapshot`, with `result` (the cached result of a
// succeeded operation, or nullptr) spliced in, not re-parsed.
std::string OperationJsonText(const Operation& op, const OperationSnapshot& snapshot, const CachedResult* result,
                              ResultView view = ResultView::kEmbedded);
nlohmann::json OperationMetadataJson(const Operation& op, const OperationSnapshot& snapshot);
// RFC 3339 UTC with milliseconds: 2026-12-16T17:26:56.123Z.
std::string FormatTime(WallClock::time_point t);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ROUTES_OPERATION_JSON_H_
