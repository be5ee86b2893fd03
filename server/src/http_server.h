// The HTTP front end of `pkbarrier serve` (cpp-httplib 0.11): routes, problem+json errors,
// CORS, request ids, access logs and request metrics. The numerical work is done by an
// AnalysisService (its own worker threads); HTTP threads only parse, look up and wait.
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
//    stream is refused with 503 + Retry-After.
//  - Access log: one JSON line per request at info, except successful GET/HEAD of
//    /v1/results/{hash}, /livez, /readyz, /metrics, /openapi.json and the dashboard (/ and
//    /web/{file}, static_assets.h), which are at debug
//    (all are counted in pkbarrier_http_requests_total).
//  - Sockets: TCP_NODELAY on every connection; the listen backlog is widened to SOMAXCONN
//    after bind (the packaged cpp-httplib listens with a backlog of 5). A keep-alive
//    connection holds an HTTP thread while it is open: serve more concurrent keep-alive
//    clients than config.http_threads and the rest wait (bench/http_bench.sh uses 64).
//
// Thread-safety: Start/Stop from one controlling thread; handlers run on httplib's pool.
#ifndef PKBARRIER_SERVER_HTTP_SERVER_H_
#define PKBARRIER_SERVER_HTTP_SERVER_H_

#include <atomic>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include <spdlog/logger.h>

#include "analysis_service.h"
#include "config.h"
#include "metrics.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace pkbarrier::server {

// Supplies the OpenAPI document served at GET /openapi.json (404 when unset).
using OpenApiProvider = std::string_view (*)();

class HttpServer {
 public:
  HttpServer(const ServerConfig& config, AnalysisService* service, Metrics* metrics,
             std::shared_ptr<spdlog::logger> logger, OpenApiProvider openapi = nullptr);
  ~HttpServer();

  // Binds config.host:config.port (0: any free port). Returns the bound port, or −1.
  int Bind();
  // Serves on the bound socket until Stop(); blocking.
  bool Listen();
  // Bind + Listen on a background thread; returns once the server accepts requests.
  // Returns the port, or −1.
  int Start();
  // Wakes long-polls and streams, stops the server, joins the background thread.
  void Stop();
  int port() const { return port_; }

 private:
  void Routes();
  // The checks before a POST that submits work: a JSON body (415) and not draining (503).
  bool AcceptsNewWork(const httplib::Request& req, httplib::Response& res);
  void Analyses(const httplib::Request& req, httplib::Response& res);
  void GetOperation(const httplib::Request& req, httplib::Response& res);
  void ListOperations(const httplib::Request& req, httplib::Response& res);
  void CancelOperation(const httplib::Request& req, httplib::Response& res);
  void Events(const httplib::Request& req, httplib::Response& res);
  void GetResult(const httplib::Request& req, httplib::Response& res);
  void PostBatch(const httplib::Request& req, httplib::Response& res);
  void GetBatch(const httplib::Request& req, httplib::Response& res);
  void BatchResults(const httplib::Request& req, httplib::Response& res);
  void SendResult(httplib::Response& res, const std::string& hash, const std::shared_ptr<const CachedResult>& result);
  bool TryHold();
  // TryHold for a streaming response; when refused, answers 503 + Retry-After itself.
  bool HoldStream(httplib::Response& res, const char* what);
  void Release();
  // Waits (in slices, so that Stop() interrupts it) until `op` is done or `until`.
  OperationSnapshot WaitDone(const Operation& op, Clock::time_point until);
  std::string RouteTemplate(const std::string& method, const std::string& path, std::string* allow) const;

  ServerConfig config_;
  AnalysisService* service_;
  Metrics* metrics_;
  std::shared_ptr<spdlog::logger> logger_;
  OpenApiProvider openapi_;
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  int port_ = -1;
  std::atomic<bool> stopping_{false};
  std::atomic<int> held_{0};
  int max_held_ = 1;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_HTTP_SERVER_H_
