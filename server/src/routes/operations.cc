// Operations (AIP-151): the paged list (without results), one operation (?wait=
// long-polls), :cancel, and its progress as Server-Sent Events.
#include <cstdlib>

#include "pkbarrier/api/problem.h"
#include "response_body.h"
#include "routes/handlers.h"
#include "routes/operation_json.h"
#include "store/redis_connection.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

#include "request_stream.h"

namespace pkbarrier::server {
namespace {

constexpr std::size_t kDefaultPageSize = 50, kMaxPageSize = 1000;

// The operation named by the path, or nullptr after answering 404.
std::shared_ptr<Operation> FindOperation(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto op = ctx.service().GetOperation(req.matches[1]);
  if (!op) ctx.SendNotFound(res, "operation", req.matches[1]);
  return op;
}

}  // namespace

void ListOperations(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  std::size_t page_size = kDefaultPageSize;
  std::uint64_t after = 0;
  std::vector<api::Violation> violations;
  if (req.has_param("page_size")) {
    const std::string v = req.get_param_value("page_size");
    char* end = nullptr;
    const unsigned long n = std::strtoul(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < 1 || n > kMaxPageSize) {
      violations.push_back({"/page_size", "must be an integer in [1, 1000]", v});
    } else {
      page_size = n;
    }
  }
  if (req.has_param("page_token") && !req.get_param_value("page_token").empty()) {
    const std::string v = req.get_param_value("page_token");
    char* end = nullptr;
    const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
    if (*end != '\0') {
      violations.push_back({"/page_token", "must be a next_page_token from a previous page", v});
    } else {
      after = n;
    }
  }
  if (!violations.empty()) {
    SendProblem(res, api::ValidationProblem(violations));
    return;
  }
  auto ops = ctx.service().ListOperations(after, page_size + 1);
  std::string text = "{\"operations\":[";
  for (std::size_t i = 0; i < ops.size() && i < page_size; ++i) {
    if (i) text += ',';
    text += OperationJsonText(*ops[i], ops[i]->Snapshot(), nullptr, ResultView::kOmitted);
  }
  text += "]";
  if (ops.size() > page_size) text += ",\"next_page_token\":\"" + std::to_string(ops[page_size - 1]->sequence()) + "\"";
  text += "}";
  SetBody(res, text, kJson);
}

void GetOperation(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto op = FindOperation(ctx, req, res);
  if (!op) return;
  OperationSnapshot snap = op->Snapshot();
  if (req.has_param("wait")) {
    const auto wait = ParseSeconds(req.get_param_value("wait"));
    if (!wait) {
      SendProblem(res, problems::InvalidWait(req.get_param_value("wait")));
      return;
    }
    bool waited = false;
    snap = ctx.LongPoll(*op, snap, *wait, &waited);
  }
  if (!snap.done()) res.set_header("Retry-After", "1");
  SetBody(res, OperationJsonText(*op, snap, ctx.ResultOf(*op, snap).get()), kJson);
}

void CancelOperation(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto op = FindOperation(ctx, req, res);
  if (!op || !MayCancel(ctx, req, op->owner(), "operation", res)) return;
  // Takes effect at once or not at all: the answer is the operation, cancelled, or 409.
  const Operation::CancelOutcome out = ctx.service().CancelOperation(*op, res.get_header_value("X-Request-Id"));
  if (!out.cancelled) {
    SendProblem(res, problems::AlreadyDone());
    return;
  }
  SetBody(res, OperationJsonText(*op, out.snapshot, nullptr), kJson);
}

void OperationEvents(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto op = FindOperation(ctx, req, res);
  if (!op) return;
  if (!ctx.HoldStream(res, "event streams")) return;
  res.set_header("Cache-Control", "no-store");
  auto seen = std::make_shared<std::uint64_t>(~std::uint64_t{0});
  const RouteContext* context = &ctx;  // outlives the stream: HttpServer::Stop joins the threads
  res.set_chunked_content_provider(
      "text/event-stream",
      [context, op, seen](std::size_t, httplib::DataSink& sink) {
        const Clock::time_point heartbeat = Clock::now() + std::chrono::seconds(15);
        OperationSnapshot s = op->Snapshot();
        while (s.version == *seen && !s.done() && !context->stopping() && Clock::now() < heartbeat &&
               !CurrentClientGone()) {
          s = op->WaitForChange(*seen, std::min(heartbeat, Clock::now() + std::chrono::milliseconds(100)));
        }
        if (CurrentClientGone()) return false;  // it hung up: end the stream and free its slot
        if (context->stopping() && !s.done()) {
          sink.done();
          return true;
        }
        std::string chunk;
        if (s.version != *seen) {
          *seen = s.version;
          nlohmann::json data = {{"name", "operations/" + op->id()}, {"metadata", OperationMetadataJson(*op, s)}};
          chunk = "event: progress\ndata: " + Dump(data) + "\n\n";
        } else {
          chunk = ": keep-alive\n\n";
        }
        if (s.done()) {
          std::shared_ptr<const CachedResult> result;
          try {
            result = context->ResultOf(*op, s);
          } catch (const store::RedisError&) {
            // The distributed store cannot be read now: end the stream without its done
            // event, and the client's EventSource reconnects (and reads it then).
            sink.done();
            return true;
          }
          chunk += "event: done\ndata: " + OperationJsonText(*op, s, result.get()) + "\n\n";
        }
        if (!sink.write(chunk.data(), chunk.size())) return false;
        if (s.done()) sink.done();
        return true;
      },
      [context](bool) { context->Release(); });
}

}  // namespace pkbarrier::server
