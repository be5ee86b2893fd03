// What the route handlers (routes/*.cc, one file per resource) share: the RouteContext
// (the service, the configuration, the access tokens, the logger and the HTTP threads that
// long-polls and streams may hold) and the helpers that read requests and write answers.
//
// Thread-safety: a RouteContext is shared by every HTTP thread; its members are const or
// atomic. Handlers run on httplib's pool.
#ifndef PKBARRIER_SERVER_ROUTES_COMMON_H_
#define PKBARRIER_SERVER_ROUTES_COMMON_H_

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <spdlog/logger.h>

#include "access_tokens.h"
#include "analysis_service.h"
#include "config.h"
#include "metrics.h"
#include "operation.h"
#include "pkbarrier/api/json_document.h"
#include "problems.h"
#include "routes/prefer.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace pkbarrier::server {

// Supplies the OpenAPI document served at GET /openapi.json (404 when unset).
using OpenApiProvider = std::string_view (*)();

inline constexpr char kJson[] = "application/json";
inline constexpr char kProblemJson[] = "application/problem+json";

class RouteContext {
 public:
  RouteContext(const ServerConfig& config, AnalysisService* service, Metrics* metrics,
               std::shared_ptr<spdlog::logger> logger, OpenApiProvider openapi, AccessTokens tokens = {});

  const ServerConfig& config() const { return config_; }
  AnalysisService& service() const { return *service_; }
  const Metrics& metrics() const { return *metrics_; }
  spdlog::logger& logger() const { return *logger_; }
  OpenApiProvider openapi_provider() const { return openapi_; }
  // The bearer tokens the service accepts; empty: no authentication.
  const AccessTokens& tokens() const { return tokens_; }
  // The caller the request's bearer token names, or nullopt (no tokens configured, no
  // token, or an unknown one: the HTTP layer has answered 401 to the last two already).
  std::optional<Caller> CallerOf(const httplib::Request& req) const;
  // The owner id of what the request submits: its caller's, or "" without tokens.
  std::string OwnerOf(const httplib::Request& req) const;
  // The parsing limits of a request body (config.max_body_bytes).
  api::Limits BodyLimits() const;

  // Long-polls and event streams hold an HTTP thread: at most half of them at once.
  bool TryHold() const;
  void Release() const;
  // The HTTP threads held now (the gauge pkbarrier_http_threads_held).
  int held() const { return held_.load(); }
  // TryHold for a streaming response; when refused, answers TooManyStreams(what) itself.
  bool HoldStream(httplib::Response& res, const std::string& what) const;
  // Waits (in 100 ms slices, so that Stop() interrupts it) until `op` is done or
  // `until`, or until the client has gone away (it hung up: nobody reads the answer).
  OperationSnapshot WaitDone(const Operation& op, Clock::time_point until) const;
  // Waits up to `seconds` for `op` (from `snap`) when a thread may be held for it;
  // `*waited` says whether it was (for Preference-Applied).
  OperationSnapshot LongPoll(const Operation& op, OperationSnapshot snap, double seconds, bool* waited) const;
  // The cached result of a succeeded `snapshot` of `op`; nullptr otherwise, or when the
  // cache no longer holds it.
  std::shared_ptr<const CachedResult> ResultOf(const Operation& op, const OperationSnapshot& snapshot) const;
  // Answers 404 for the operation or batch `id` (`what`) that does not exist: of another
  // run of the service, or of this one.
  void SendNotFound(httplib::Response& res, const std::string& what, const std::string& id) const;

  // Set by HttpServer::Stop(): waits and streams end.
  bool stopping() const { return stopping_.load(); }
  void SetStopping() { stopping_ = true; }

 private:
  const ServerConfig config_;
  AnalysisService* const service_;
  Metrics* const metrics_;
  const std::shared_ptr<spdlog::logger> logger_;
  const OpenApiProvider openapi_;
  const AccessTokens tokens_;
  const int max_held_;
  mutable std::atomic<int> held_{0};
  std::atomic<bool> stopping_{false};
};

// Compact JSON text; invalid UTF-8 replaced.
std::string Dump(const nlohmann::json& j);
// Answers with `problem`: its status, its headers, its document as application/problem+json.
void SendProblem(httplib::Response& res, const Problem& problem);

// Whether `s` is a result hash: 64 lower-case hex digits.
bool IsResultHash(const std::string& s);

// Seconds from "30", "30s", "1.5s", capped at 60; nullopt when malformed.
std::optional<double> ParseSeconds(std::string text);
// The wait preference of the request's Prefer fields (routes/prefer.h), capped at 60 s.
std::optional<WaitPreference> PreferWait(const httplib::Request& req);

// The checks before a POST that submits work: a JSON body (415) and not draining (503).
// False when it answered.
bool AcceptsNewWork(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// Whether the request may cancel what `owner` submitted (an operation or batch, `what`):
// always without tokens or for something submitted without one, else only the same
// token's. False after answering 403.
bool MayCancel(const RouteContext& ctx, const httplib::Request& req, const std::string& owner, const std::string& what,
               httplib::Response& res);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ROUTES_COMMON_H_
