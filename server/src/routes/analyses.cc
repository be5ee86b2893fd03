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
  SubmitOutcome out = ctx.service().Submit(request.value(), request_id, ctx.OwnerOf(req));
  switch (out.kind) {
    case SubmitOutcome::Kind::kCached:
      SendResult(res, out.hash, out.cached);
      return;
    case SubmitOutcome::Kind::kQueueFull:
      SendProblem(res, problems::QueueFull());
      return;
    case SubmitOutcome::Kind::kStoreUnavailable:
      SendProblem(res, problems::StoreUnavailable());
      return;
    case SubmitOutcome::Kind::kResultsUnfetched:
      SendProblem(res, problems::ResultsUnfetched(out.room));
      return;
    case SubmitOutcome::Kind::kDraining:
      SendProblem(res, problems::Draining());
      return;
    case SubmitOutcome::Kind::kQueued:
    case SubmitOutcome::Kind::kJoined:
      break;
  }
  const std::optional<WaitPreference> wait = PreferWait(req);
  bool waited = false;
  const OperationSnapshot snap = ctx.LongPoll(*out.op, out.op->Snapshot(), wait ? wait->seconds : 0.0, &waited);
  res.set_header("Location", "/v1/operations/" + out.op->id());
  // The wait actually applied: its capped value, when a thread could be held for it (or
  // the operation was done at once).
  if (wait && (waited || snap.done())) res.set_header("Preference-Applied", wait->applied);
  // Without Prefer: wait the answer is always 202 + the operation (even if it is done).
  const std::shared_ptr<const CachedResult> result = ctx.ResultOf(*out.op, snap);
  if (wait && wait->seconds > 0 && snap.done()) {
    if (result) {
      SendResult(res, out.hash, result);  // the result the worker cached, with its typed status
    } else if (snap.error) {
      SendProblem(res, problems::OperationProblem(*snap.error));
    } else {
      SendProblem(res, problems::ResultEvicted(out.hash));
    }
    return;
  }
  res.status = 202;
  res.set_header("Retry-After", "1");
  SetBody(res, OperationJsonText(*out.op, snap, result.get()), kJson);
}

}  // namespace pkbarrier::server
