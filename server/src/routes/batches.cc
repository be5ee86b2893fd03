// Batches: POST /v1/batches (api/batch.h expands and validates the body), the batch
// document, :cancel, its results as NDJSON, one line per item in item order once it is done
// (the result read from the cache then: an evicted one is a result-evicted error), and its
// summary (the items' swept values and figures of merit, JSON or CSV).
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <initializer_list>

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

// The quality factor (RFC 9110 §12.4.2) that the Accept header `accept` gives the media
// type `type` ("text/csv"): the q of the most specific range that matches it (the type
// itself, then "text/*", then "*/*"), 1 when that range has no q, 0 when none matches.
// Types and parameter names compare case-insensitively; only a parameter named exactly q
// is the quality.
double AcceptQuality(const std::string& accept, const std::string& type) {
  const auto lower = [](std::string text) {
    for (char& ch : text) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return text;
  };
  const auto trim = [](std::string text) {
    text.erase(0, text.find_first_not_of(" \t"));
    text.erase(text.find_last_not_of(" \t") + 1);
    return text;
  };
  const std::string wildcard = type.substr(0, type.find('/')) + "/*";
  int best_specificity = 0;  // 3: the type, 2: type/*, 1: */*
  double quality = 0.0;
  std::size_t start = 0;
  while (start <= accept.size()) {
    const std::size_t end = std::min(accept.find(',', start), accept.size());
    const std::string range = accept.substr(start, end - start);
    start = end + 1;
    std::size_t at = range.find(';');
    const std::string media = lower(trim(range.substr(0, at)));
    const int specificity = media == type ? 3 : media == wildcard ? 2 : media == "*/*" ? 1 : 0;
    if (specificity == 0 || specificity < best_specificity) continue;
    double q = 1.0;
    while (at != std::string::npos) {
      const std::size_t next = range.find(';', at + 1);
      const std::string parameter = range.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
      const std::size_t equals = parameter.find('=');
      if (equals != std::string::npos && lower(trim(parameter.substr(0, equals))) == "q") {
        const std::string value = trim(parameter.substr(equals + 1));
        char* parsed_end = nullptr;
        const double parsed = std::strtod(value.c_str(), &parsed_end);
        // A malformed q makes the range unacceptable rather than preferred.
        q = parsed_end != value.c_str() && *parsed_end == '\0' && parsed >= 0.0 && parsed <= 1.0 ? parsed : 0.0;
      }
      at = next;
    }
    if (specificity > best_specificity) {
      best_specificity = specificity;
      quality = q;
    } else {
      quality = std::max(quality, q);  // the same range listed twice: its better q
    }
  }
  return quality;
}

// Whether the batch summary is asked for as CSV: ?format=csv (or json), else an Accept
// header that gives text/csv a higher quality than application/json (no Accept, or a tie:
// JSON).
bool WantsCsv(const httplib::Request& req) {
  if (req.has_param("format")) return req.get_param_value("format") == "csv";
  if (!req.has_header("Accept")) return false;
  const std::string accept = req.get_header_value("Accept");
  return AcceptQuality(accept, "text/csv") > AcceptQuality(accept, "application/json");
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
                                         ctx.OwnerOf(req), api::BatchParametersOf(doc.value()));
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

void BatchSummary(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto batch = FindBatch(ctx, req, res);
  if (!batch) return;
  if (req.has_param("format") && req.get_param_value("format") != "csv" && req.get_param_value("format") != "json") {
    SendProblem(res, problems::InvalidSummaryFormat(req.get_param_value("format")));
    return;
  }
  std::vector<api::BatchSummaryRow> rows;
  rows.reserve(batch->items.size());
  try {
    for (const BatchItem& item : batch->items) {
      const api::BatchItemView view = ViewOf(item);
      api::BatchSummaryRow row;
      row.result_hash = item.hash;
      row.state = view.state;
      row.status = view.status;
      row.params = item.params;
      // Only an ok result's figures are read (the rest are missing values), by a look that
      // is not the result's first read: a held result stays held for its download (a
      // result in memory or in the durable store is found by Peek).
      if (view.state == "succeeded" && view.status == "ok") {
        auto result = ctx.service().cache().Peek(item.hash);
        // Peek answers a miss when the distributed store cannot be read; Read throws then
        // (RedisError: 503 below), so that an outage is not shown as evicted results. A
        // result that is in no tier is a miss for both (its figures are missing values).
        if (!result) result = ctx.service().ReadResult(item.hash);
        if (result) row.summary = api::SummaryOfDocument(result->body);
      }
      rows.push_back(std::move(row));
    }
  } catch (const store::RedisError&) {  // the distributed store cannot be read now
    SendProblem(res, problems::StoreUnavailable());
    return;
  }
  res.set_header("Vary", "Accept");
  if (WantsCsv(req)) {
    SetBody(res, api::RenderBatchSummaryCsv(batch->sweep_pointers, rows), "text/csv; charset=utf-8; header=present");
  } else {
    SetBody(res, api::RenderBatchSummary(batch->id, batch->sweep_pointers, rows), kJson);
  }
}

}  // namespace pkbarrier::server
