// The problem documents (RFC 9457) that the HTTP layer answers, one named constructor per
// document: each text, type and status is written here once. A Problem also carries the
// headers that belong to it (Retry-After on 429/503, Allow on 405, Connection: close when
// the request body was left unread). Only this layer picks HTTP codes.
//
// Validation problems (400, a list of violations) and internal errors (500) come from
// api/problem.h; the problem of an operation that ended without a result (cancelled,
// deadline, shutdown, internal error) is rendered here from its typed OperationError.
//
// Plain value types and pure functions: safe from any thread.
#ifndef PKBARRIER_SERVER_PROBLEMS_H_
#define PKBARRIER_SERVER_PROBLEMS_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/exports.h"
#include "pkbarrier/api/validation.h"
#include "request_head.h"
#include "result_cache.h"

namespace pkbarrier::server {

struct OperationError;

struct Problem {
  // {"type", "title", "status", "detail", ...}; "status" is the HTTP status of the answer.
  nlohmann::json document;
  // Response headers that belong to the problem.
  std::vector<std::pair<std::string, std::string>> headers;

  Problem(nlohmann::json doc) : document(std::move(doc)) {}  // NOLINT: a document is a Problem
  Problem(nlohmann::json doc, std::vector<std::pair<std::string, std::string>> h)
      : document(std::move(doc)), headers(std::move(h)) {}
  int status() const { return document.value("status", 500); }
};

namespace problems {

// 503 draining + Retry-After 5: the service is shutting down and refuses new work.
Problem Draining();
// 429 results-unfetched + Retry-After 5: finished results that no client has fetched yet
// fill the result cache (AnalysisService::Submit's admission); the figures of `room`.
Problem ResultsUnfetched(const ResultRoom& room);
// 503 store-unavailable + Retry-After 5: the durable store (--data-dir) cannot write now
// (disk full, unwritable, its bound reached by results not yet read); nothing was accepted.
Problem StoreUnavailable();
// 429 queue-full + Retry-After 1: no room in the work queue for one analysis.
Problem QueueFull();
// 429 queue-full + Retry-After 1: no room for all of a batch's new items at once.
Problem QueueFullForBatch();
// 503 queue-full + Retry-After 1: readiness while the work queue is full.
Problem NotReadyQueueFull();
// 503 too-many-streams + Retry-After 1: every HTTP thread that may be held is held;
// `what` names the refused kind ("event streams", "streams").
Problem TooManyStreams(const std::string& what);
// 404 not-found for each kind of resource.
Problem NoSuchResource();  // no route matches the path
Problem NoSuchOperation();
Problem NoSuchBatch();
// 404 from-another-run: an id made by another run of the service (ids carry the start
// time of the run that made them, resource_ids.h) that this run does not have: one before a
// restart of an in-memory service (--data-dir ''), an operation past its time to live, or a
// batch (batches are not stored). `what` is "operation" or "batch"; the times are RFC 3339.
Problem FromAnotherRun(const std::string& what, const std::string& id_run_start, const std::string& this_run_start);
Problem NoSuchResult();
Problem NotAResultHash();
Problem NoSuchDashboardFile();
Problem NoOpenApiDocument();
// 405 method-not-allowed + Allow: `allow` lists the route's methods.
Problem MethodNotAllowed(const std::string& method, const std::string& allow);
// 401 unauthorized + WWW-Authenticate: Bearer realm="pkbarrier" (RFC 6750 §3; with
// error="invalid_token" when `token_given`): the service has access tokens and the request
// has no `Authorization: Bearer` token (`token_given` false), or one it does not know.
Problem Unauthorized(bool token_given);
// 403 forbidden: the request's token is known but lacks `scope` ("read", "submit").
Problem MissingScope(const std::string& scope);
// 403 forbidden: cancelling an operation or batch (`what`) that another token submitted.
Problem NotTheSubmitter(const std::string& what);
// 409 already-done: cancelling an operation (or every operation of a batch) that is done.
Problem AlreadyDone();
Problem BatchAlreadyDone();
// 410 result-evicted: the "error" of a succeeded operation whose result the cache no
// longer holds (evicted, or larger than the cache's budget); submitting the request
// again computes it again under the same hash.
Problem ResultEvicted(const std::string& result_hash);
// 409 export-unavailable: the result `result_hash` exists but has no file of `format`
// (api/exports.h: another kind, a status that is not ok, no isosurface, its value function
// no longer kept), with "reason" (ExportRefusalReasonToString), "format" and "result_hash";
// `value_function_request`, when not null, is the request whose result holds the value
// function (POSTing it computes it again).
Problem ExportUnavailable(const api::ExportRefusal& refusal, api::ExportFormat format, const std::string& result_hash,
                          const nlohmann::json& value_function_request = nullptr);
// 411 length-required + Connection: close: a transfer-encoded request body.
Problem LengthRequired();
// 400 bad-host: an HTTP/1.1 request without exactly one Host field (RFC 9112 §3.2).
Problem BadHost(std::size_t host_fields);
// The answer to a request head the connection reactor refuses (request_head.h), with
// Connection: close: 400 bad-request (syntax), 414 uri-too-long, 431
// headers-too-large, 501 not-implemented (an unknown method), 505
// http-version-not-supported.
Problem RequestHeadRefused(HeadError error, const HeadLimits& limits, const std::string& method);
// 408 request-timeout + Connection: close: the request's head and body did not arrive
// within `seconds` of its first byte.
Problem RequestTimeout(double seconds);
// 503 too-many-connections + Retry-After 1 + Connection: close: `max_connections` are
// open and none is idle.
Problem TooManyConnections(std::size_t max_connections);
// 413 payload-too-large + Connection: close: the Content-Length exceeds `max_body_bytes`.
Problem PayloadTooLarge(std::size_t max_body_bytes);
// 413 payload-too-large + Connection: close: httplib found the body too large.
Problem PayloadTooLarge();
// 415 unsupported-encoding + Connection: close: a content-encoded request body.
Problem UnsupportedEncoding();
// 415 unsupported-media-type: the body of a POST that submits work is not JSON.
Problem UnsupportedMediaType();
// 422 unsolvable: a result whose status is not "ok", answered where the result would
// be (the caller appends the result document itself as "result").
Problem Unsolvable(const std::string& result_status, const std::string& message, const std::string& result_hash);
// 413 (the result size) or 422 (memory, work) over-budget: a request (or a batch) whose
// predicted cost passes the budget, refused before it runs; or, `measured`, an operation
// ended by the runtime guard. {"type": .../problems/over-budget, "title", "status",
// "detail" (OverBudget::Detail), "resource" (output|memory|work), "unit" (bytes |
// cpu_seconds), "predicted" or "measured" (the figure), "budget", "fields" (JSON
// Pointers that drive it), "basis" (how it was counted), "batch" (a batch's sum)}. The CLI
// prints the same document.
Problem OverBudget(const api::OverBudget& over);
// A refused request or batch (api/validation.h): its validation problem (400), or its
// over-budget problem.
Problem RefusalProblem(const api::Refusal& refusal);
// 400 validation: a ?wait= that is not a number of seconds.
Problem InvalidWait(const std::string& value);
// 400: the batch summary's ?format= is neither csv nor json.
Problem InvalidSummaryFormat(const std::string& value);
// 500 internal: an exception escaped a handler (its text stays in the log).
Problem HandlerException(const std::string& request_id);
// Any other HTTP error httplib reports (http-<status>).
Problem HttpError(int status);
// The problem of an operation that ended without a result: 409 cancelled (before it
// started, or by a client), 504 deadline, 503 shutdown, 413/422 over-budget (OverBudget
// with its measured figure), 500 internal.
Problem OperationProblem(const OperationError& error);

}  // namespace problems

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_PROBLEMS_H_
