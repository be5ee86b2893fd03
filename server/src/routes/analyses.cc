// POST /v1/analyses: validate and check the predicted cost against the budget, then answer from the cache, or queue (202 + the operation),
// or, with Prefer: wait=N, wait up to N s for the result.
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/validation.h"
#include "response_body.h"
#include "routes/handlers.h"
#include "routes/operation_json.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {
namespace {

// A result where the answer is the result: 200 with it when its status is "ok", else a
// 422 problem that carries it.
void SendResult(httplib::Response& res, const std::string& hash, const std::shared_ptr<const CachedResult>& cached) {
  const CachedResult& result = *cached;
  res.set_header("Content-Location", "/v1/results/" + hash);
  res.set_header("ETag", "\"" + hash + "\"");
  if (result.status == Status::kOk) {
    res.status = 200;
    SetBody(res, std::shared_ptr<const std::string>(cached, &cached->body), kJson);  // shared, not copied
    return;
  }
  const Problem problem = problems::Unsolvable(StatusToString(result.status), result.message, hash);
  std::string text = Dump(problem.document);
  text.pop_back();
  text += ",\"result\":" + result.body + "}";
  res.status = problem.status();
  SetBody(res, text, kProblemJson);
}

}  // namespace

void PostAnalysis(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!AcceptsNewWork(ctx, req, res)) return;
  auto request = api::AdmitAnalysisRequest(req.body, ctx.BodyLimits(), ctx.config().RequestBudget());
  if (!request) {
    SendProblem(res, problems::RefusalProblem(request.error()));
    return;
  }
  const std::string request_id = res.get_header_value("X-Request-Id");
  SubmitOutcome out = ctx.service().Submit(request.value(), request_id);
  switch (out.kind) {
    case SubmitOutcome::Kind::kCached:
      SendResult(res, out.hash, out.cached);
      return;
    case SubmitOutcome::Kind::kQueueFull:
      SendProblem(res, problems::QueueFull());
      return;
    case SubmitOutcome::Kind::kDraining:
      SendProblem(res, problems::Draining());
      return;
    case SubmitOutcome::Kind::kQueued:
    case SubmitOutcome::Kind::kJoined:
      break;
  }
  std::string applied;
  const double wait = PreferWait(req, &applied);
  const OperationSnapshot snap = ctx.LongPoll(*out.op, out.op->Snapshot(), wait);
  res.set_header("Location", "/v1/operations/" + out.op->id());
  // Without Prefer: wait the answer is always 202 + the operation (even if it is done).
  if (wait > 0 && snap.done()) {
    if (!applied.empty()) res.set_header("Preference-Applied", applied);
    if (snap.state == OperationState::kSucceeded && snap.result) {
      SendResult(res, out.hash, snap.result);  // the result the worker cached, with its typed status
    } else {
      SendProblem(res, snap.error ? problems::OperationProblem(*snap.error) : api::InternalProblem("operation failed"));
    }
    return;
  }
  res.status = 202;
  res.set_header("Retry-After", "1");
  SetBody(res, OperationJsonText(*out.op, snap), kJson);
}

}  // namespace pkbarrier::server
