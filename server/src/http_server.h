// The HTTP front end of `pkbarrier serve` (cpp-httplib 0.11): the server's life cycle and
// what every request goes through (CORS, request ids, refused bodies, problem+json errors,
// access logs and request metrics); the routes are in routes/ (route_table.h, one handler
// file per resource). The numerical work is done by an AnalysisService (its own worker
// threads); HTTP threads only parse, look up and wait.
//
// Connections: httplib accepts them, and a ConnectionReactor (connection_reactor.h) holds
// them between requests and frames each request (request_head.h); a complete request is
// answered by httplib's own parser, routing and writer on one of config.http_threads
// worker threads. So slow or idle clients hold no thread, a head has a deadline and
// limits, pipelined requests are answered in order, and beyond config.max_connections a
// new connection is refused at once (503). The listening socket is bound without
// SO_REUSEPORT: a second server on a port in use fails to bind.
//
// Choices (also documented in the OpenAPI document):
//  - POST /v1/analyses answers 200 with the result when it is cached or finishes within
//    `Prefer: wait=N` (N capped at 60 s); otherwise 202 + Location + Retry-After.
//  - A result whose status is not "ok" (no_solution, out_of_domain, solver_failure) is a
//    successful operation (its response is the result document, cached and served by
//    GET /v1/results/{hash} with 200: the resource is the result, whatever its status).
//    Where POST /v1/analyses would answer the result synchronously, such a result is a 422
//    problem+json (type .../problems/unsolvable) with the reason in "detail", the result
//    hash and the result document in "result".
//  - An operation that failed (internal error: 500, deadline: 504) or was cancelled
//    (409; shutdown: 503) carries that problem in its "error"; a synchronous answer uses
//    the problem's status.
//  - Long-polls (?wait=, Prefer: wait) and event streams hold an HTTP thread: at most half
//    of the HTTP threads may be held; beyond that a long-poll answers at once and a
//    stream is refused with 503 + Retry-After. A client that hangs up frees its slot
//    within ~100 ms.
//  - Access log: one JSON line per request at info, except successful GET/HEAD of
//    /v1/results/{hash}, /livez, /readyz, /metrics, /openapi.json and the dashboard (/ and
//    /web/{file}, static_assets.h), which are at debug
//    (all are counted in pkbarrier_http_requests_total).
//  - Access log: every line has duration_ms (from the request's first byte to its last
//    byte written) and response_bytes (status line, headers and body).
//  - Access (access_tokens.h): with tokens, each request to an endpoint with a scope in the
//    route table needs `Authorization: Bearer TOKEN` of a token with that scope: 401 +
//    WWW-Authenticate without one or for an unknown one, 403 without the scope; checked
//    after routing (404, 405 first), before the body's checks. OPTIONS, /livez, /readyz
//    and the dashboard need none. Without tokens every request is allowed.
//  - Sockets: TCP_NODELAY on every connection; the listen backlog is widened to SOMAXCONN
//    after bind (the packaged cpp-httplib listens with a backlog of 5).
//
// Thread-safety: Start/Stop from one controlling thread; handlers run on httplib's pool.
#ifndef PKBARRIER_SERVER_HTTP_SERVER_H_
#define PKBARRIER_SERVER_HTTP_SERVER_H_

#include <memory>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "analysis_service.h"
#include "config.h"
#include "connection_reactor.h"
#include "metrics.h"
#include "routes/common.h"

namespace pkbarrier::server {

class HttpServer {
 public:
  HttpServer(const ServerConfig& config, AnalysisService* service, Metrics* metrics,
             std::shared_ptr<spdlog::logger> logger, OpenApiProvider openapi = nullptr, AccessTokens tokens = {});
  ~HttpServer();

  // Binds config.host:config.port (0: any free port). Returns the bound port, or −1
  // (bind_error() says why: e.g. the address is in use).
  int Bind();
  const std::string& bind_error() const { return bind_error_; }
  // Serves on the bound socket until Stop(); blocking.
  bool Listen();
  // Bind + Listen on a background thread; returns once the server accepts requests.
  // Returns the port, or −1.
  int Start();
  // Wakes long-polls and streams, stops accepting, closes idle connections, lets answers
  // in progress finish (about a second at most), joins every thread.
  void Stop();
  int port() const { return port_; }

 private:
  class Httplib;
  // One line of the access log and the request counter, for the answers of httplib and of
  // the reactor alike.
  struct Access {
    std::string method, path, request_id, remote;
    int status = 0;
    ReactorClock::time_point start;
    std::size_t response_bytes = 0;
  };
  void LogAccess(const Access& access);
  // Answers one framed request (a worker thread).
  AfterAnswer Serve(Connection& connection, bool close);
  // The reactor's own answer to a refused request or connection.
  std::string Refuse(const Refusal& refusal);
  // What every request goes through, before and after its route (CORS, OPTIONS, refused
  // bodies, errors, exceptions, the access log and request metrics).
  void InstallHooks();
  // Registers every route of the route table (routes/route_table.h) with httplib.
  void RegisterRoutes();

  const ServerConfig config_;
  Metrics* metrics_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<RouteContext> context_;
  std::unique_ptr<Httplib> http_;
  std::unique_ptr<ConnectionReactor> reactor_;
  std::thread thread_;
  int port_ = -1;
  std::string bind_error_;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_HTTP_SERVER_H_
