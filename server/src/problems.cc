#include "problems.h"

#include <sstream>

#include "operation.h"
#include "pkbarrier/api/problem.h"

namespace pkbarrier::server::problems {
namespace {

nlohmann::json Document(int status, const std::string& type, const std::string& title, const std::string& detail) {
  return {{"type", "https://pkbarrier.dev/problems/" + type}, {"title", title}, {"status", status}, {"detail", detail}};
}

Problem NotFound(const std::string& detail) { return Document(404, "not-found", "Not Found", detail); }

Problem RetryAfter(nlohmann::json document, const char* seconds) {
  return Problem(std::move(document), {{"Retry-After", seconds}});
}

Problem ClosingConnection(nlohmann::json document) {
  return Problem(std::move(document), {{"Connection", "close"}});
}

}  // namespace

Problem Draining() {
  return RetryAfter(Document(503, "draining", "Service Unavailable", "the service is shutting down"), "5");
}

Problem ResultsUnfetched(const ResultRoom& room) {
  auto mb = [](std::size_t bytes) { return api::FigureText(static_cast<double>(bytes) / 1e6) + " MB"; };
  nlohmann::json document = Document(
      429, "results-unfetched", "Too Many Requests",
      "finished results that no client has fetched yet (" + mb(room.held_bytes) +
          ") and the predicted results of the operations in flight (" + mb(room.reserved_bytes) +
          ") leave no room for this request's predicted " + mb(room.predicted_bytes) + " in the " +
          mb(room.held_limit_bytes) + " (three quarters of the result cache of " + mb(room.cache_bytes) +
          ", --cache-bytes) that results not yet read may take: a result is kept until its first read, so fetch "
          "the finished operations' results (GET /v1/operations/{id} or /v1/results/{hash}) or retry later");
  document["held_bytes"] = room.held_bytes;
  document["reserved_bytes"] = room.reserved_bytes;
  document["predicted_bytes"] = room.predicted_bytes;
  document["held_limit_bytes"] = room.held_limit_bytes;
  document["cache_bytes"] = room.cache_bytes;
  return RetryAfter(std::move(document), "5");
}

Problem StoreUnavailable() {
  return RetryAfter(Document(503, "store-unavailable", "Service Unavailable",
                             "the store (the data directory, --data-dir, or Redis, --store) cannot keep or read "
                             "operations and results now (a full or unwritable disk, Redis unreachable or full; the "
                             "service's log says which); nothing already accepted is lost; retry later"),
                    "5");
}

Problem QueueFull() {
  return RetryAfter(Document(429, "queue-full", "Too Many Requests", "the work queue is full; retry later"), "1");
}

Problem QueueFullForBatch() {
  return RetryAfter(
      Document(429, "queue-full", "Too Many Requests", "the work queue has no room for this batch; retry later"), "1");
}

Problem NotReadyQueueFull() {
  return RetryAfter(Document(503, "queue-full", "Service Unavailable", "the work queue is full"), "1");
}

Problem TooManyStreams(const std::string& what) {
  return RetryAfter(Document(503, "too-many-streams", "Service Unavailable", "too many concurrent " + what), "1");
}

Problem NoSuchResource() { return NotFound("no such resource"); }
Problem NoSuchOperation() {
  return NotFound("no such operation in this run of the service (it expired after its time to live, or never existed)");
}
Problem NoSuchBatch() {
  return NotFound("no such batch in this run of the service (it expired after its time to live, or never existed)");
}

Problem FromAnotherRun(const std::string& what, const std::string& id_run_start, const std::string& this_run_start) {
  nlohmann::json document =
      Document(404, "from-another-run", "Not Found",
               "this " + what + " id was made by another run of the service (started " + id_run_start +
                   ", before a restart or in another process); this run started " + this_run_start +
                   " and does not have it: operations survive a restart only with a data directory (--data-dir) "
                   "and until their time to live ends, batches not at all; submit the request again");
  document["id_run_start"] = id_run_start;
  document["run_start"] = this_run_start;
  return document;
}
Problem ExportUnavailable(const api::ExportRefusal& refusal, api::ExportFormat format, const std::string& result_hash,
                          const nlohmann::json& value_function_request) {
  nlohmann::json document = Document(409, "export-unavailable", "Conflict",
                                     std::string("this result has no ") + api::ExportFileName(format) + ": " +
                                         refusal.detail);
  document["reason"] = api::ExportRefusalReasonToString(refusal.reason);
  document["format"] = api::ExportFormatToString(format);
  document["result_hash"] = result_hash;
  if (!value_function_request.is_null()) document["value_function_request"] = value_function_request;
  return document;
}

Problem NoSuchResult() { return NotFound("no such result (not computed yet, or evicted from the cache)"); }
Problem NotAResultHash() { return NotFound("a result hash is 64 lower-case hex digits"); }
Problem NoSuchDashboardFile() { return NotFound("no such dashboard file"); }
Problem NoOpenApiDocument() { return NotFound("this build has no OpenAPI document"); }

Problem MethodNotAllowed(const std::string& method, const std::string& allow) {
  return Problem(Document(405, "method-not-allowed", "Method Not Allowed",
                          method + " is not allowed here; allowed: " + allow),
                 {{"Allow", allow}});
}

Problem Unauthorized(bool token_given) {
  std::string challenge = "Bearer realm=\"pkbarrier\"";
  if (token_given) challenge += ", error=\"invalid_token\"";
  return Problem(Document(401, "unauthorized", "Unauthorized",
                          token_given ? "the bearer token is not one of this service's"
                                      : "this service needs a bearer token: send Authorization: Bearer TOKEN"),
                 {{"WWW-Authenticate", challenge}});
}

Problem MissingScope(const std::string& scope) {
  nlohmann::json document =
      Document(403, "forbidden", "Forbidden", "the bearer token does not have the scope \"" + scope + "\" this needs");
  document["scope"] = scope;
  return document;
}

Problem NotTheSubmitter(const std::string& what) {
  return Document(403, "forbidden", "Forbidden",
                  "only the token that submitted this " + what + " may cancel it");
}

Problem AlreadyDone() { return Document(409, "already-done", "Conflict", "the operation is already done"); }

Problem BatchAlreadyDone() {
  return Document(409, "already-done", "Conflict", "every operation of the batch is already done");
}

Problem ResultEvicted(const std::string& result_hash) {
  nlohmann::json document =
      Document(410, "result-evicted", "Gone",
               "the operation succeeded, but its result is no longer in the cache (evicted, or larger than the "
               "cache's budget); submit the request again to compute it again (result hash " +
                   result_hash + ")");
  document["result_hash"] = result_hash;
  return document;
}

Problem LengthRequired() {
  return ClosingConnection(
      Document(411, "length-required", "Length Required",
               "chunked or otherwise transfer-encoded request bodies are not accepted; send Content-Length"));
}

Problem BadHost(std::size_t host_fields) {
  return Document(400, "bad-host", "Bad Request",
                  "an HTTP/1.1 request must have exactly one Host header field; this one has " +
                      std::to_string(host_fields));
}

Problem RequestHeadRefused(HeadError error, const HeadLimits& limits, const std::string& method) {
  auto bad = [](const std::string& detail) {
    return ClosingConnection(Document(400, "bad-request", "Bad Request", detail));
  };
  switch (error) {
    case HeadError::kRequestLineTooLong:
      return ClosingConnection(Document(414, "uri-too-long", "URI Too Long",
                                        "the request line exceeds " + std::to_string(limits.max_request_line_bytes) +
                                            " bytes"));
    case HeadError::kHeadTooLarge:
      return ClosingConnection(Document(431, "headers-too-large", "Request Header Fields Too Large",
                                        "the request head exceeds " + std::to_string(limits.max_head_bytes) +
                                            " bytes"));
    case HeadError::kTooManyHeaderFields:
      return ClosingConnection(Document(431, "headers-too-large", "Request Header Fields Too Large",
                                        "the request has more than " + std::to_string(limits.max_header_fields) +
                                            " header fields"));
    case HeadError::kUnknownMethod:
      return ClosingConnection(Document(501, "not-implemented", "Not Implemented",
                                        "the method " + method + " is not implemented by this server"));
    case HeadError::kVersionNotSupported:
      return ClosingConnection(Document(505, "http-version-not-supported", "HTTP Version Not Supported",
                                        "this server speaks HTTP/1.1 and HTTP/1.0"));
    case HeadError::kMalformedRequestLine:
      return bad("the request line is not `method SP request-target SP HTTP-version`");
    case HeadError::kBareLineFeed: return bad("a line of the request head ends in a bare LF (CRLF is required)");
    case HeadError::kObsoleteLineFolding:
      return bad("a header field is folded over several lines (obsolete line folding is not accepted)");
    case HeadError::kMalformedHeaderField:
      return bad("a header field is not `name: value` (a token name, no whitespace before the colon, no control "
                 "characters in the value)");
    case HeadError::kBadContentLength:
      return bad("Content-Length is not a decimal number, or several Content-Length values differ");
    case HeadError::kNone: break;
  }
  return bad("the request head is malformed");
}

Problem RequestTimeout(double seconds) {
  std::ostringstream s;
  s << seconds;
  return ClosingConnection(Document(408, "request-timeout", "Request Timeout",
                                    "the request's head and body did not arrive within " + s.str() +
                                        " s of its first byte"));
}

Problem TooManyConnections(std::size_t max_connections) {
  return Problem(Document(503, "too-many-connections", "Service Unavailable",
                          "the server has " + std::to_string(max_connections) +
                              " open connections and none is idle; retry later"),
                 {{"Retry-After", "1"}, {"Connection", "close"}});
}

Problem PayloadTooLarge(std::size_t max_body_bytes) {
  return ClosingConnection(Document(413, "payload-too-large", "Content Too Large",
                                    "the request body exceeds " + std::to_string(max_body_bytes) + " bytes"));
}

Problem PayloadTooLarge() {
  return ClosingConnection(Document(413, "payload-too-large", "Content Too Large", "the request body is too large"));
}

Problem UnsupportedEncoding() {
  return ClosingConnection(Document(415, "unsupported-encoding", "Unsupported Media Type",
                                    "content-encoded request bodies are not accepted"));
}

Problem UnsupportedMediaType() {
  return Document(415, "unsupported-media-type", "Unsupported Media Type", "the request body must be application/json");
}

Problem Unsolvable(const std::string& result_status, const std::string& message, const std::string& result_hash) {
  nlohmann::json document = Document(422, "unsolvable", "The analysis has no solution",
                                     message.empty() ? "status " + result_status : message);
  document["result_status"] = result_status;
  document["result_hash"] = result_hash;
  return document;
}

Problem OverBudget(const api::OverBudget& over) {
  const int status = over.resource == api::Resource::kOutput ? 413 : 422;
  nlohmann::json document = Document(status, "over-budget", over.measured ? "Over budget" : "Over budget (predicted)",
                                     over.Detail());
  document["resource"] = api::ResourceToString(over.resource);
  document["unit"] = api::ResourceUnit(over.resource);
  document[over.measured ? "measured" : "predicted"] = over.figure;
  document["budget"] = over.budget;
  document["fields"] = over.fields;
  document["basis"] = over.basis;
  if (over.batch) document["batch"] = true;
  return document;
}

Problem RefusalProblem(const api::Refusal& refusal) {
  if (refusal.over_budget) return OverBudget(*refusal.over_budget);
  return api::ValidationProblem(refusal.violations);
}

Problem InvalidWait(const std::string& value) {
  return api::ValidationProblem({{"/wait", "must be a number of seconds like 30s (at most 60)", value}});
}

Problem InvalidSummaryFormat(const std::string& value) {
  return api::ValidationProblem({{"/format", "must be csv or json", value}});
}

Problem HandlerException(const std::string& request_id) {
  return api::InternalProblem("internal error (request id " + request_id + ")");
}

Problem HttpError(int status) {
  const std::string code = std::to_string(status);
  return Document(status, "http-" + code, "HTTP " + code, "the request could not be served");
}

Problem OperationProblem(const OperationError& error) {
  using Reason = OperationError::Reason;
  switch (error.reason) {
    case Reason::kCancelledBeforeStart:
      return Document(409, "cancelled", "Operation cancelled", "the operation was cancelled before it started");
    case Reason::kCancelledByClient:
      return Document(409, "cancelled", "Operation cancelled", "the operation was cancelled by a client");
    case Reason::kDeadline:
      return Document(504, "deadline", "Deadline exceeded",
                      "the analysis ran longer than the deadline of " + std::to_string(error.deadline_s) + " s");
    case Reason::kShutdown:
      return Document(503, "shutdown", "Service shutting down", "the service stopped before the operation finished");
    case Reason::kOverBudget:
      if (error.over_budget) return OverBudget(*error.over_budget);
      break;
    case Reason::kInternal:
      break;
  }
  return api::InternalProblem(error.request_id.empty()
                                  ? "internal error while computing the analysis"
                                  : "internal error while computing the analysis (request id " + error.request_id + ")");
}

}  // namespace pkbarrier::server::problems
