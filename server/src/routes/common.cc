#include "routes/common.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include "request_stream.h"
#include "resource_ids.h"
#include "response_body.h"
#include "routes/operation_json.h"

namespace pkbarrier::server {
namespace {

constexpr double kMaxWaitS = 60.0;

bool IsJsonContentType(const std::string& ct) {
  std::string t = ct.substr(0, ct.find(';'));
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return t == "application/json";
}

}  // namespace

RouteContext::RouteContext(const ServerConfig& config, AnalysisService* service, Metrics* metrics,
                           std::shared_ptr<spdlog::logger> logger, OpenApiProvider openapi, AccessTokens tokens)
    : config_(config),
      service_(service),
      metrics_(metrics),
      logger_(std::move(logger)),
      openapi_(openapi),
      tokens_(std::move(tokens)),
      max_held_(std::max(1, config.http_threads / 2)) {}

std::optional<Caller> RouteContext::CallerOf(const httplib::Request& req) const {
  if (tokens_.empty()) return std::nullopt;
  return tokens_.Identify(req.get_header_value("Authorization")).caller;
}

std::string RouteContext::OwnerOf(const httplib::Request& req) const {
  const std::optional<Caller> caller = CallerOf(req);
  return caller ? caller->owner : std::string();
}

api::Limits RouteContext::BodyLimits() const {
  api::Limits limits;
  limits.max_body_bytes = config_.max_body_bytes;
  return limits;
}

bool RouteContext::TryHold() const {
  if (held_.fetch_add(1) >= max_held_) {
    held_.fetch_sub(1);
    return false;
  }
  return true;
}

void RouteContext::Release() const { held_.fetch_sub(1); }

bool RouteContext::HoldStream(httplib::Response& res, const std::string& what) const {
  if (TryHold()) return true;
  SendProblem(res, problems::TooManyStreams(what));
  return false;
}

OperationSnapshot RouteContext::WaitDone(const Operation& op, Clock::time_point until) const {
  OperationSnapshot s = op.Snapshot();
  while (!s.done() && !stopping() && Clock::now() < until && !CurrentClientGone()) {
    s = op.WaitUntilDone(std::min(until, Clock::now() + std::chrono::milliseconds(100)));
  }
  return s;
}

OperationSnapshot RouteContext::LongPoll(const Operation& op, OperationSnapshot snap, double seconds,
                                         bool* waited) const {
  *waited = false;
  if (seconds > 0 && !snap.done() && TryHold()) {
    *waited = true;
    snap = WaitDone(op, Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds)));
    Release();
  }
  return snap;
}

std::shared_ptr<const CachedResult> RouteContext::ResultOf(const Operation& op, const OperationSnapshot& s) const {
  if (s.state != OperationState::kSucceeded) return nullptr;
  return service_->ReadResult(op.result_hash());
}

void RouteContext::SendNotFound(httplib::Response& res, const std::string& what, const std::string& id) const {
  // With the distributed store an id of another process is looked up in Redis: not found
  // there is not found (expired, or never made), whichever run made it.
  if (const auto made = RunStartOf(id); made && FromAnotherRun(id) && config_.store.empty()) {
    SendProblem(res, problems::FromAnotherRun(what, FormatTime(*made), FormatTime(RunStart())));
  } else {
    SendProblem(res, what == "batch" ? problems::NoSuchBatch() : problems::NoSuchOperation());
  }
}

std::string Dump(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

void SendProblem(httplib::Response& res, const Problem& problem) {
  for (const auto& [name, value] : problem.headers) res.set_header(name.c_str(), value);
  res.status = problem.status();
  SetBody(res, Dump(problem.document), kProblemJson);
}

bool IsResultHash(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

std::optional<double> ParseSeconds(std::string text) {
  if (!text.empty() && text.back() == 's') text.pop_back();
  if (text.empty() || text.size() > 20) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v) || v < 0) return std::nullopt;
  return std::min(v, kMaxWaitS);
}

std::optional<WaitPreference> PreferWait(const httplib::Request& req) {
  std::vector<std::string> fields;
  for (std::size_t i = 0; i < req.get_header_value_count("Prefer"); ++i) fields.push_back(req.get_header_value("Prefer", i));
  return PreferredWait(fields, kMaxWaitS);
}

bool AcceptsNewWork(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!IsJsonContentType(req.get_header_value("Content-Type"))) {
    SendProblem(res, problems::UnsupportedMediaType());
    return false;
  }
  if (ctx.service().draining()) {
    SendProblem(res, problems::Draining());
    return false;
  }
  return true;
}

bool MayCancel(const RouteContext& ctx, const httplib::Request& req, const std::string& owner, const std::string& what,
               httplib::Response& res) {
  if (ctx.tokens().empty() || owner.empty() || ctx.OwnerOf(req) == owner) return true;
  SendProblem(res, problems::NotTheSubmitter(what));
  return false;
}

}  // namespace pkbarrier::server
