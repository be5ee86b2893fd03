#include "problems.h"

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
Problem NoSuchOperation() { return NotFound("no such operation (it may have expired)"); }
Problem NoSuchBatch() { return NotFound("no such batch (it may have expired)"); }
Problem NoSuchResult() { return NotFound("no such result (not computed yet, or evicted from the cache)"); }
Problem NotAResultHash() { return NotFound("a result hash is 64 lower-case hex digits"); }
Problem NoSuchDashboardFile() { return NotFound("no such dashboard file"); }
Problem NoOpenApiDocument() { return NotFound("this build has no OpenAPI document"); }

Problem MethodNotAllowed(const std::string& method, const std::string& allow) {
  return Problem(Document(405, "method-not-allowed", "Method Not Allowed",
                          method + " is not allowed here; allowed: " + allow),
                 {{"Allow", allow}});
}

Problem AlreadyDone() { return Document(409, "already-done", "Conflict", "the operation is already done"); }

Problem LengthRequired() {
  return ClosingConnection(
      Document(411, "length-required", "Length Required",
               "chunked or otherwise transfer-encoded request bodies are not accepted; send Content-Length"));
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
