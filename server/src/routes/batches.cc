// Batches: POST /v1/batches (api/batch.h expands and validates the body), the batch
// document, :cancel, and its results as NDJSON, one line per item in item order once it
// is done (the result read from the cache then: an evicted one is a result-evicted error).
#include "pkbarrier/api/batch.h"
#include "pkbarrier/api/problem.h"
#include "response_body.h"
#include "routes/handlers.h"
#include "routes/operation_json.h"
#include "store/redis_connection.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {
namespace {

api::BatchItemView ViewOf(const BatchItem& item) {
  api::BatchItemView v;
  v.result_hash = item.hash;
  if (item.cached_status) {
    v.state = "succeeded";
    v.status = StatusToString(*item.cached_status);
    return v;
  }
  const OperationSnapshot s = item.op->Snapshot();
  v.state = OperationStateToString(s.state);
  v.operation = "operations/" + item.op->id();
  v.progress = s.progress;
  if (s.result_status) v.status = StatusToString(*s.result_status);
  if (s.error) v.error = problems::OperationProblem(*s.error).document;
  return v;
}

std::string BatchJsonText(const Batch& batch) {
  std::vector<api::BatchItemView> views;
  views.reserve(batch.items.size());
  for (const BatchItem& item : batch.items) views.push_back(ViewOf(item));
  return api::RenderBatch(batch.id, FormatTime(batch.create_time), views);
}

// The batch named by the path, or nullptr after answering 404.
std::shared_ptr<Batch> FindBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto batch = ctx.service().GetBatch(req.matches[1]);
  if (!batch) ctx.SendNotFound(res, "batch", req.matches[1]);
  return batch;
}

}  // namespace

void PostBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!AcceptsNewWork(ctx, req, res)) return;
  auto doc = api::ParseJsonDocument(req.body, ctx.BodyLimits());
  if (!doc) {
    SendProblem(res, api::ValidationProblem(doc.error()));
    return;
  }
  auto requests = api::ValidateBatch(doc.value(), ctx.config().RequestBudget());
  if (!requests) {
    SendProblem(res, problems::RefusalProblem(requests.error()));
    return;
  }
  SubmitOutcome::Kind refused = SubmitOutcome::Kind::kQueued;
  ResultRoom room;
  auto batch = ctx.service().SubmitBatch(requests.value(), res.get_header_value("X-Request-Id"), &refused, &room,
                                         ctx.OwnerOf(req));
  if (!batch) {
    SendProblem(res, refused == SubmitOutcome::Kind::kDraining           ? problems::Draining()
                     : refused == SubmitOutcome::Kind::kResultsUnfetched ? problems::ResultsUnfetched(room)
                     : refused == SubmitOutcome::Kind::kStoreUnavailable ? problems::StoreUnavailable()
                                                                          : problems::QueueFullForBatch());
    return;
  }
  res.status = 202;
  res.set_header("Location", "/v1/batches/" + batch->id);
  res.set_header("Retry-After", "1");
  SetBody(res, BatchJsonText(*batch), kJson);
}

void GetBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto batch = FindBatch(ctx, req, res);
  if (batch) SetBody(res, BatchJsonText(*batch), kJson);
}

void CancelBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto batch = FindBatch(ctx, req, res);
  if (!batch || !MayCancel(ctx, req, batch->owner, "batch", res)) return;
  if (ctx.service().CancelBatch(*batch, res.get_header_value("X-Request-Id")) == 0) {
    SendProblem(res, problems::BatchAlreadyDone());
    return;
  }
  SetBody(res, BatchJsonText(*batch), kJson);
}

void BatchResults(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto batch = FindBatch(ctx, req, res);
  if (!batch || !ctx.HoldStream(res, "streams")) return;
  auto next = std::make_shared<std::size_t>(0);
  const RouteContext* context = &ctx;  // outlives the stream: HttpServer::Stop joins the threads
  res.set_chunked_content_provider(
      "application/x-ndjson",
      [context, batch, next](std::size_t, httplib::DataSink& sink) {
        if (*next >= batch->items.size() || context->stopping()) {
          sink.done();
          return true;
        }
        const std::size_t i = (*next)++;
        const BatchItem& item = batch->items[i];
        std::optional<std::string> operation;
        std::string state = "succeeded";
        std::optional<nlohmann::json> error;
        if (item.op) {
          const OperationSnapshot s = context->WaitDone(*item.op, Clock::now() + std::chrono::hours(24));
          if (!s.done()) return false;  // the client went away, or the server stops
          operation = "operations/" + item.op->id();
          state = OperationStateToString(s.state);
          if (s.error) error = problems::OperationProblem(*s.error).document;
        }
        std::shared_ptr<const CachedResult> result;
        try {
          if (!error) result = context->service().ReadResult(item.hash);
          if (!error && !result) error = problems::ResultEvicted(item.hash).document;
        } catch (const store::RedisError&) {  // the distributed store cannot be read now
          error = problems::StoreUnavailable().document;
        }
        std::string line = api::RenderBatchResultLine(i, item.hash, operation, state, result ? &result->body : nullptr,
                                                      error ? &*error : nullptr);
        line += '\n';
        return sink.write(line.data(), line.size());
      },
      [context](bool) { context->Release(); });
}

}  // namespace pkbarrier::server
