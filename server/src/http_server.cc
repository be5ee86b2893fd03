#include "http_server.h"

#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <regex>

#include "pkbarrier/api/json_document.h"
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/api/version.h"
#include "response_body.h"
#include "static_assets.h"

namespace pkbarrier::server {
namespace {

constexpr const char kProblemJson[] = "application/problem+json";
constexpr const char kJson[] = "application/json";
constexpr double kMaxWaitS = 60.0;
constexpr std::size_t kMaxBatchItems = 1000;
constexpr std::size_t kDefaultPageSize = 50, kMaxPageSize = 1000;

// A route's path template; "{name}" matches one or more characters other than '/' and
// the characters in `exclude`. Matched by hand: std::regex cost several microseconds per
// request in the access log and metrics of the hot GET /v1/results path.
struct RouteInfo {
  std::string path_template;
  std::string methods;  // comma-separated
  std::string exclude;  // characters a parameter may not contain, besides '/'
};

const std::vector<RouteInfo>& RouteTable() {
  static const std::vector<RouteInfo> table = {
      {"/v1/analyses", "POST, OPTIONS", ""},
      {"/v1/operations", "GET, OPTIONS", ""},
      {"/v1/operations/{id}", "GET, OPTIONS", ":"},
      {"/v1/operations/{id}:cancel", "POST, OPTIONS", ":"},
      {"/v1/operations/{id}/events", "GET, OPTIONS", ":"},
      {"/v1/results/{hash}", "GET, HEAD, OPTIONS", ""},
      {"/v1/batches", "POST, OPTIONS", ""},
      {"/v1/batches/{id}", "GET, OPTIONS", ""},
      {"/v1/batches/{id}/results", "GET, OPTIONS", ""},
      {"/livez", "GET, HEAD, OPTIONS", ""},
      {"/readyz", "GET, HEAD, OPTIONS", ""},
      {"/metrics", "GET, HEAD, OPTIONS", ""},
      {"/openapi.json", "GET, HEAD, OPTIONS", ""},
      {"/", "GET, HEAD, OPTIONS", ""},
      {"/web/{file}", "GET, HEAD, OPTIONS", ""},
  };
  return table;
}

bool MatchesTemplate(const std::string& path, const RouteInfo& route) {
  const std::string& t = route.path_template;
  std::size_t i = 0, j = 0;
  while (j < t.size()) {
    if (t[j] == '{') {
      j = t.find('}', j) + 1;
      const std::size_t start = i;
      while (i < path.size() && path[i] != '/' && route.exclude.find(path[i]) == std::string::npos) ++i;
      if (i == start) return false;
    } else {
      if (i >= path.size() || path[i] != t[j]) return false;
      ++i;
      ++j;
    }
  }
  return i == path.size();
}

nlohmann::json ProblemJson(int status, const std::string& type, const std::string& title, const std::string& detail) {
  return {{"type", "https://pkbarrier.dev/problems/" + type}, {"title", title}, {"status", status}, {"detail", detail}};
}

std::string Dump(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

void SendProblemJson(httplib::Response& res, const nlohmann::json& problem) {
  res.status = problem.value("status", 500);
  SetBody(res, Dump(problem), kProblemJson);
}

void SendProblem(httplib::Response& res, int status, const std::string& type, const std::string& title,
                 const std::string& detail) {
  SendProblemJson(res, ProblemJson(status, type, title, detail));
}

// Seconds from "30", "30s", "1.5s"; nullopt when malformed.
std::optional<double> ParseSeconds(std::string text) {
  if (!text.empty() && text.back() == 's') text.pop_back();
  if (text.empty() || text.size() > 20) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v) || v < 0) return std::nullopt;
  return std::min(v, kMaxWaitS);
}

// The N of "Prefer: wait=N" (RFC 7240), capped; 0 when absent.
double PreferWait(const httplib::Request& req, std::string* applied) {
  const std::string prefer = req.get_header_value("Prefer");
  std::smatch m;
  static const std::regex re(R"((?:^|[;,\s])wait\s*=\s*([0-9]+(?:\.[0-9]+)?))");
  if (!std::regex_search(prefer, m, re)) return 0.0;
  const auto s = ParseSeconds(m[1].str());
  if (!s) return 0.0;
  *applied = "wait=" + m[1].str();
  return *s;
}

bool IsJsonContentType(const std::string& ct) {
  std::string t = ct.substr(0, ct.find(';'));
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return t == "application/json";
}

bool IsHash(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

std::string ValidRequestId(const std::string& given) {
  if (given.empty() || given.size() > 128) return RandomId();
  for (char c : given) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == ':')) return RandomId();
  }
  return given;
}

std::string BatchJsonText(const Batch& batch) {
  nlohmann::json items = nlohmann::json::array();
  std::map<std::string, int> counts = {{"queued", 0}, {"running", 0}, {"succeeded", 0}, {"failed", 0}, {"cancelled", 0}};
  int not_ok = 0;
  for (std::size_t i = 0; i < batch.items.size(); ++i) {
    const BatchItem& item = batch.items[i];
    nlohmann::json j = {{"index", i}, {"result_hash", item.hash}};
    std::string state;
    std::string status;
    if (item.cached) {
      state = "succeeded";
      status = item.cached->status;
    } else {
      const OperationSnapshot s = item.op->Snapshot();
      state = OperationStateToString(s.state);
      j["operation"] = "operations/" + item.op->id();
      j["progress"] = s.progress;
      if (s.state == OperationState::kSucceeded) {
        // The response text is the result; its status is cheap to read back from the cache
        // entry the worker stored, but the entry may be evicted: parse only the status.
        const auto parsed = nlohmann::json::parse(*s.response, nullptr, false);
        if (!parsed.is_discarded()) status = parsed.value("status", "");
      }
      if (s.error) j["error"] = *s.error;
    }
    j["state"] = state;
    if (!status.empty()) {
      j["status"] = status;
      if (status != "ok") ++not_ok;
    }
    ++counts[state];
    items.push_back(std::move(j));
  }
  const int total = static_cast<int>(batch.items.size());
  const bool done = counts["queued"] + counts["running"] == 0;
  std::string state;
  if (!done) {
    state = counts["running"] + counts["succeeded"] + counts["failed"] + counts["cancelled"] > 0 ? "running" : "queued";
  } else if (counts["succeeded"] == total) {
    state = "succeeded";
  } else if (counts["succeeded"] == 0) {
    state = "failed";
  } else {
    state = "partially_succeeded";
  }
  nlohmann::json j = {{"name", "batches/" + batch.id},
                      {"create_time", FormatTime(batch.create_time)},
                      {"done", done},
                      {"state", state},
                      {"counts", {{"total", total}, {"not_ok_results", not_ok}}},
                      {"items", std::move(items)}};
  for (const auto& [k, v] : counts) j["counts"][k] = v;
  return Dump(j);
}

// Debian's cpp-httplib 0.11 is a compiled library built with a listen backlog of 5
// (CPPHTTPLIB_LISTEN_BACKLOG): a burst of new connections (64 clients without keep-alive)
// overflows it, and the kernel drops the handshakes, which clients see as 1 s SYN
// retransmissions or reset connections. The listening socket is private to httplib, so
// find it among this process's descriptors (listening, bound to `port`) and listen()
// again with a wider backlog: on Linux that only changes the backlog.
void WidenListenBacklog(int port) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd", ec)) {
    char* end = nullptr;
    const std::string name = entry.path().filename().string();
    const long fd = std::strtol(name.c_str(), &end, 10);
    if (*end != '\0' || fd < 0) continue;
    int listening = 0;
    socklen_t len = sizeof listening;
    if (::getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || !listening) continue;
    sockaddr_storage addr{};
    socklen_t addr_len = sizeof addr;
    if (::getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&addr), &addr_len) != 0) continue;
    int bound = -1;
    if (addr.ss_family == AF_INET) bound = ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
    if (addr.ss_family == AF_INET6) bound = ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port);
    if (bound == port) ::listen(static_cast<int>(fd), SOMAXCONN);
  }
}

}  // namespace

HttpServer::HttpServer(const ServerConfig& config, AnalysisService* service, Metrics* metrics,
                       std::shared_ptr<spdlog::logger> logger, OpenApiProvider openapi)
    : config_(config),
      service_(service),
      metrics_(metrics),
      logger_(std::move(logger)),
      openapi_(openapi),
      http_(std::make_unique<httplib::Server>()) {
  max_held_ = std::max(1, config_.http_threads / 2);
  const int threads = config_.http_threads;
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle's algorithm
  // holds the body's last segment until the client's delayed ACK (~40 ms per response on
  // a keep-alive connection).
  http_->set_tcp_nodelay(true);
  http_->set_keep_alive_timeout(config_.keep_alive_s);
  http_->set_keep_alive_max_count(1000);
  http_->set_read_timeout(10, 0);
  http_->set_write_timeout(10, 0);
  http_->set_payload_max_length(config_.max_body_bytes);
  Routes();
}

HttpServer::~HttpServer() { Stop(); }

int HttpServer::Bind() {
  if (config_.port == 0) {
    port_ = http_->bind_to_any_port(config_.host);
  } else {
    port_ = http_->bind_to_port(config_.host, config_.port) ? config_.port : -1;
  }
  if (port_ > 0) WidenListenBacklog(port_);
  return port_;
}

bool HttpServer::Listen() { return http_->listen_after_bind(); }

int HttpServer::Start() {
  if (Bind() < 0) return -1;
  thread_ = std::thread([this] { Listen(); });
  while (!http_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return port_;
}

void HttpServer::Stop() {
  stopping_ = true;
  // stop() does nothing before is_running(): wait for the listener if it is starting.
  if (thread_.joinable()) {
    while (!http_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  http_->stop();
  if (thread_.joinable()) thread_.join();
}

bool HttpServer::TryHold() {
  if (held_.fetch_add(1) >= max_held_) {
    held_.fetch_sub(1);
    return false;
  }
  return true;
}

void HttpServer::Release() { held_.fetch_sub(1); }

bool HttpServer::HoldStream(httplib::Response& res, const char* what) {
  if (TryHold()) return true;
  res.set_header("Retry-After", "1");
  SendProblem(res, 503, "too-many-streams", "Service Unavailable", std::string("too many concurrent ") + what);
  return false;
}

OperationSnapshot HttpServer::WaitDone(const Operation& op, Clock::time_point until) {
  OperationSnapshot s = op.Snapshot();
  while (!s.done() && !stopping_ && Clock::now() < until) {
    s = op.WaitUntilDone(std::min(until, Clock::now() + std::chrono::milliseconds(100)));
  }
  return s;
}

std::string HttpServer::RouteTemplate(const std::string& method, const std::string& path, std::string* allow) const {
  for (const RouteInfo& r : RouteTable()) {
    if (MatchesTemplate(path, r)) {
      if (allow) *allow = r.methods;
      (void)method;
      return r.path_template;
    }
  }
  return "unmatched";
}

void HttpServer::Routes() {
  httplib::Server& s = *http_;
  const ServerConfig cfg = config_;

  s.set_pre_routing_handler([this, cfg](const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Request-Id", ValidRequestId(req.get_header_value("X-Request-Id")));
    res.set_header("Access-Control-Allow-Origin", "*");
    res.set_header("Access-Control-Expose-Headers", "Location, ETag, Retry-After, X-Request-Id, Preference-Applied");
    if (req.method == "OPTIONS") {
      std::string allow;
      RouteTemplate(req.method, req.path, &allow);
      if (allow.empty()) allow = "GET, POST, OPTIONS";
      res.status = 204;
      res.set_header("Allow", allow);
      res.set_header("Access-Control-Allow-Methods", allow);
      res.set_header("Access-Control-Allow-Headers", "Content-Type, Prefer, If-None-Match, X-Request-Id");
      res.set_header("Access-Control-Max-Age", "600");
      return httplib::Server::HandlerResponse::Handled;
    }
    // Refuse bodies we would not read safely, before reading them (the payload limit of
    // cpp-httplib checks only Content-Length). The unread body makes the connection unusable.
    if (req.has_header("Transfer-Encoding")) {
      res.set_header("Connection", "close");
      SendProblem(res, 411, "length-required", "Length Required",
                  "chunked or otherwise transfer-encoded request bodies are not accepted; send Content-Length");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string encoding = req.get_header_value("Content-Encoding");
    if (!encoding.empty() && encoding != "identity") {
      res.set_header("Connection", "close");
      SendProblem(res, 415, "unsupported-encoding", "Unsupported Media Type",
                  "content-encoded request bodies are not accepted");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("Content-Length")) {
      const std::string cl = req.get_header_value("Content-Length");
      char* end = nullptr;
      const unsigned long long n = std::strtoull(cl.c_str(), &end, 10);
      if (cl.empty() || *end != '\0' || n > cfg.max_body_bytes) {
        res.set_header("Connection", "close");
        SendProblem(res, 413, "payload-too-large", "Content Too Large",
                    "the request body exceeds " + std::to_string(cfg.max_body_bytes) + " bytes");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  s.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request& req, httplib::Response& res) {
    // A handler already answered: a body, or (response_body.h) a body provider.
    if (!res.body.empty() || res.content_provider_) return httplib::Server::HandlerResponse::Unhandled;
    if (res.status == 404) {
      std::string allow;
      if (RouteTemplate(req.method, req.path, &allow) != "unmatched") {
        res.set_header("Allow", allow);
        SendProblem(res, 405, "method-not-allowed", "Method Not Allowed", req.method + " is not allowed here; allowed: " + allow);
        return httplib::Server::HandlerResponse::Handled;
      }
      SendProblem(res, 404, "not-found", "Not Found", "no such resource");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (res.status == 413) {
      res.set_header("Connection", "close");
      SendProblem(res, 413, "payload-too-large", "Content Too Large", "the request body is too large");
      return httplib::Server::HandlerResponse::Handled;
    }
    const int status = res.status;
    SendProblem(res, status, "http-" + std::to_string(status), "HTTP " + std::to_string(status), "the request could not be served");
    return httplib::Server::HandlerResponse::Handled;
  }));

  s.set_exception_handler([this](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    logger_->error(Dump({{"event", "handler_exception"}, {"path", req.path}, {"what", what},
                         {"request_id", res.get_header_value("X-Request-Id")}}));
    SendProblemJson(res, api::InternalProblem("internal error (request id " + res.get_header_value("X-Request-Id") + ")"));
  });

  s.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    const std::string route = RouteTemplate(req.method, req.path, nullptr);
    metrics_->CountHttpRequest(route, req.method, res.status);
    // Successful reads of results and of the probes and scrapes are logged at debug (they
    // are counted in pkbarrier_http_requests_total); everything else at info. A synchronous log
    // line per cached-result read cost about a fifth of the throughput of that path.
    const bool quiet = res.status < 400 && (req.method == "GET" || req.method == "HEAD") &&
                       (route == "/v1/results/{hash}" || route == "/livez" || route == "/readyz" ||
                        route == "/metrics" || route == "/openapi.json" || route == "/" ||
                        route == "/web/{file}");
    const spdlog::level::level_enum level = quiet ? spdlog::level::debug : spdlog::level::info;
    if (!logger_->should_log(level)) return;
    logger_->log(level, Dump({{"event", "http_request"}, {"method", req.method}, {"route", route}, {"path", req.path},
                              {"status", res.status}, {"request_id", res.get_header_value("X-Request-Id")},
                              {"remote", req.remote_addr}}));
  });

  s.Post("/v1/analyses", [this](const httplib::Request& q, httplib::Response& r) { Analyses(q, r); });
  s.Get("/v1/operations", [this](const httplib::Request& q, httplib::Response& r) { ListOperations(q, r); });
  s.Get(R"(/v1/operations/([^/:]+))", [this](const httplib::Request& q, httplib::Response& r) { GetOperation(q, r); });
  s.Post(R"(/v1/operations/([^/:]+):cancel)",
         [this](const httplib::Request& q, httplib::Response& r) { CancelOperation(q, r); });
  s.Get(R"(/v1/operations/([^/:]+)/events)", [this](const httplib::Request& q, httplib::Response& r) { Events(q, r); });
  s.Get(R"(/v1/results/([^/]+))", [this](const httplib::Request& q, httplib::Response& r) { GetResult(q, r); });
  s.Post("/v1/batches", [this](const httplib::Request& q, httplib::Response& r) { PostBatch(q, r); });
  s.Get(R"(/v1/batches/([^/]+))", [this](const httplib::Request& q, httplib::Response& r) { GetBatch(q, r); });
  s.Get(R"(/v1/batches/([^/]+)/results)",
        [this](const httplib::Request& q, httplib::Response& r) { BatchResults(q, r); });
  s.Get("/livez", [](const httplib::Request&, httplib::Response& r) { SetBody(r, "{\"status\":\"ok\"}", kJson); });
  s.Get("/readyz", [this](const httplib::Request&, httplib::Response& r) {
    if (service_->draining()) {
      r.set_header("Retry-After", "5");
      SendProblem(r, 503, "draining", "Service Unavailable", "the service is shutting down");
    } else if (!service_->Ready()) {
      r.set_header("Retry-After", "1");
      SendProblem(r, 503, "queue-full", "Service Unavailable", "the work queue is full");
    } else {
      SetBody(r, "{\"status\":\"ready\"}", kJson);
    }
  });
  s.Get("/metrics", [this](const httplib::Request&, httplib::Response& r) {
    SetBody(r, metrics_->Render(), Metrics::kContentType);
  });
  s.Get("/openapi.json", [this](const httplib::Request&, httplib::Response& r) {
    if (openapi_ == nullptr) {
      SendProblem(r, 404, "not-found", "Not Found", "this build has no OpenAPI document");
      return;
    }
    const std::string_view doc = openapi_();
    SetBody(r, std::string(doc), kJson);
  });
  // The dashboard (web/, static_assets.h): a client of the API above, nothing more.
  s.Get("/", [](const httplib::Request& q, httplib::Response& r) {
    if (const StaticAsset* a = FindStaticAsset("index.html")) ServeStaticAsset(q, r, *a);
  });
  s.Get(R"(/web/([^/]+))", [](const httplib::Request& q, httplib::Response& r) {
    if (const StaticAsset* a = FindStaticAsset(q.matches[1].str())) {
      ServeStaticAsset(q, r, *a);
    } else {
      SendProblem(r, 404, "not-found", "Not Found", "no such dashboard file");
    }
  });
}

void HttpServer::SendResult(httplib::Response& res, const std::string& hash,
                            const std::shared_ptr<const CachedResult>& cached) {
  const CachedResult& result = *cached;
  res.set_header("Content-Location", "/v1/results/" + hash);
  res.set_header("ETag", "\"" + hash + "\"");
  if (result.status == "ok") {
    res.status = 200;
    SetBody(res, std::shared_ptr<const std::string>(cached, &cached->body), kJson);  // shared, not copied
    return;
  }
  nlohmann::json problem = ProblemJson(422, "unsolvable", "The analysis has no solution",
                                       result.message.empty() ? "status " + result.status : result.message);
  problem["result_status"] = result.status;
  problem["result_hash"] = hash;
  std::string text = Dump(problem);
  text.pop_back();
  text += ",\"result\":" + result.body + "}";
  res.status = 422;
  SetBody(res, text, kProblemJson);
}

bool HttpServer::AcceptsNewWork(const httplib::Request& req, httplib::Response& res) {
  if (!IsJsonContentType(req.get_header_value("Content-Type"))) {
    SendProblem(res, 415, "unsupported-media-type", "Unsupported Media Type", "the request body must be application/json");
    return false;
  }
  if (service_->draining()) {
    res.set_header("Retry-After", "5");
    SendProblem(res, 503, "draining", "Service Unavailable", "the service is shutting down");
    return false;
  }
  return true;
}

void HttpServer::Analyses(const httplib::Request& req, httplib::Response& res) {
  if (!AcceptsNewWork(req, res)) return;
  api::Limits limits;
  limits.max_body_bytes = config_.max_body_bytes;
  auto request = api::ParseAnalysisRequest(req.body, limits);
  if (!request) {
    SendProblemJson(res, api::ValidationProblem(request.error()));
    return;
  }
  const std::string request_id = res.get_header_value("X-Request-Id");
  SubmitOutcome out = service_->Submit(request.value(), request_id);
  switch (out.kind) {
    case SubmitOutcome::Kind::kCached:
      SendResult(res, out.hash, out.cached);
      return;
    case SubmitOutcome::Kind::kQueueFull:
      res.set_header("Retry-After", "1");
      SendProblem(res, 429, "queue-full", "Too Many Requests", "the work queue is full; retry later");
      return;
    case SubmitOutcome::Kind::kDraining:
      res.set_header("Retry-After", "5");
      SendProblem(res, 503, "draining", "Service Unavailable", "the service is shutting down");
      return;
    case SubmitOutcome::Kind::kQueued:
    case SubmitOutcome::Kind::kJoined:
      break;
  }
  std::string applied;
  const double wait = PreferWait(req, &applied);
  OperationSnapshot snap = out.op->Snapshot();
  if (wait > 0 && !snap.done() && TryHold()) {
    snap = WaitDone(*out.op, Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait)));
    Release();
  }
  res.set_header("Location", "/v1/operations/" + out.op->id());
  // Without Prefer: wait the answer is always 202 + the operation (even if it is done).
  if (wait > 0 && snap.done()) {
    if (!applied.empty()) res.set_header("Preference-Applied", applied);
    if (snap.state == OperationState::kSucceeded) {
      // The worker cached the result with its status (RunOne): answer from that entry. Only a
      // result the cache did not keep (larger than the cache, or already evicted) is re-read.
      std::shared_ptr<const CachedResult> result = service_->PeekResult(out.hash);
      if (!result) {
        auto reread = std::make_shared<CachedResult>();
        reread->body = *snap.response;
        const auto parsed = nlohmann::json::parse(reread->body, nullptr, false);
        reread->status = parsed.is_discarded() ? "" : parsed.value("status", "");
        reread->message = parsed.is_discarded() ? "" : parsed.value("message", "");
        result = std::move(reread);
      }
      SendResult(res, out.hash, result);
    } else {
      SendProblemJson(res, snap.error.value_or(api::InternalProblem("operation failed")));
    }
    return;
  }
  res.status = 202;
  res.set_header("Retry-After", "1");
  SetBody(res, out.op->ToJsonText(snap), kJson);
}

void HttpServer::GetOperation(const httplib::Request& req, httplib::Response& res) {
  auto op = service_->GetOperation(req.matches[1]);
  if (!op) {
    SendProblem(res, 404, "not-found", "Not Found", "no such operation (it may have expired)");
    return;
  }
  OperationSnapshot snap = op->Snapshot();
  if (req.has_param("wait")) {
    const auto wait = ParseSeconds(req.get_param_value("wait"));
    if (!wait) {
      SendProblemJson(res, api::ValidationProblem({{"/wait", "must be a number of seconds like 30s (at most 60)",
                                                     req.get_param_value("wait")}}));
      return;
    }
    if (*wait > 0 && !snap.done() && TryHold()) {
      snap = WaitDone(*op, Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*wait)));
      Release();
    }
  }
  if (!snap.done()) res.set_header("Retry-After", "1");
  SetBody(res, op->ToJsonText(snap), kJson);
}

void HttpServer::ListOperations(const httplib::Request& req, httplib::Response& res) {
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
    SendProblemJson(res, api::ValidationProblem(violations));
    return;
  }
  auto ops = service_->ListOperations(after, page_size + 1);
  std::string text = "{\"operations\":[";
  for (std::size_t i = 0; i < ops.size() && i < page_size; ++i) {
    if (i) text += ',';
    text += ops[i]->ToJsonText(ops[i]->Snapshot());
  }
  text += "]";
  if (ops.size() > page_size) text += ",\"next_page_token\":\"" + std::to_string(ops[page_size - 1]->sequence()) + "\"";
  text += "}";
  SetBody(res, text, kJson);
}

void HttpServer::CancelOperation(const httplib::Request& req, httplib::Response& res) {
  auto op = service_->GetOperation(req.matches[1]);
  if (!op) {
    SendProblem(res, 404, "not-found", "Not Found", "no such operation (it may have expired)");
    return;
  }
  if (op->Snapshot().done()) {
    SendProblem(res, 409, "already-done", "Conflict", "the operation is already done");
    return;
  }
  const OperationSnapshot snap = op->RequestCancel(Operation::CancelReason::kClient);
  logger_->info(Dump({{"event", "operation_cancel_requested"}, {"operation", op->id()},
                      {"request_id", res.get_header_value("X-Request-Id")}}));
  SetBody(res, op->ToJsonText(snap), kJson);
}

void HttpServer::Events(const httplib::Request& req, httplib::Response& res) {
  auto op = service_->GetOperation(req.matches[1]);
  if (!op) {
    SendProblem(res, 404, "not-found", "Not Found", "no such operation (it may have expired)");
    return;
  }
  if (!HoldStream(res, "event streams")) return;
  res.set_header("Cache-Control", "no-store");
  auto seen = std::make_shared<std::uint64_t>(~std::uint64_t{0});
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, op, seen](std::size_t, httplib::DataSink& sink) {
        const Clock::time_point heartbeat = Clock::now() + std::chrono::seconds(15);
        OperationSnapshot s = op->Snapshot();
        while (s.version == *seen && !s.done() && !stopping_ && Clock::now() < heartbeat) {
          s = op->WaitForChange(*seen, std::min(heartbeat, Clock::now() + std::chrono::milliseconds(100)));
        }
        if (stopping_ && !s.done()) {
          sink.done();
          return true;
        }
        std::string chunk;
        if (s.version != *seen) {
          *seen = s.version;
          nlohmann::json data = {{"name", "operations/" + op->id()}, {"metadata", op->MetadataJson(s)}};
          chunk = "event: progress\ndata: " + Dump(data) + "\n\n";
        } else {
          chunk = ": keep-alive\n\n";
        }
        if (s.done()) chunk += "event: done\ndata: " + op->ToJsonText(s) + "\n\n";
        if (!sink.write(chunk.data(), chunk.size())) return false;
        if (s.done()) sink.done();
        return true;
      },
      [this](bool) { Release(); });
}

void HttpServer::GetResult(const httplib::Request& req, httplib::Response& res) {
  const std::string hash = req.matches[1];
  if (!IsHash(hash)) {
    SendProblem(res, 404, "not-found", "Not Found", "a result hash is 64 lower-case hex digits");
    return;
  }
  auto result = service_->PeekResult(hash);
  if (!result) {
    SendProblem(res, 404, "not-found", "Not Found", "no such result (not computed yet, or evicted from the cache)");
    return;
  }
  const std::string etag = "\"" + hash + "\"";
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "public, max-age=31536000, immutable");
  const std::string inm = req.get_header_value("If-None-Match");
  if (!inm.empty() && (inm == "*" || inm.find(etag) != std::string::npos)) {
    res.status = 304;
    return;
  }
  SetBody(res, std::shared_ptr<const std::string>(result, &result->body), kJson);  // shared, not copied
}

void HttpServer::PostBatch(const httplib::Request& req, httplib::Response& res) {
  if (!AcceptsNewWork(req, res)) return;
  api::Limits limits;
  limits.max_body_bytes = config_.max_body_bytes;
  auto doc = api::ParseJsonDocument(req.body, limits);
  if (!doc) {
    SendProblemJson(res, api::ValidationProblem(doc.error()));
    return;
  }
  const nlohmann::json& body = doc.value();
  std::vector<api::Violation> violations;
  std::vector<nlohmann::json> items;
  if (!body.is_object()) {
    violations.push_back({"", "must be an object {\"items\": [...]} or {\"base\": {...}, \"sweep\": {...}}", nullptr});
  } else {
    for (const auto& [key, value] : body.items()) {
      if (key != "items" && key != "base" && key != "sweep") violations.push_back({"/" + key, "unknown field", nullptr});
    }
    const bool has_items = body.contains("items");
    const bool has_sweep = body.contains("base") || body.contains("sweep");
    if (has_items == has_sweep) {
      violations.push_back({"", "exactly one of \"items\" or \"base\" + \"sweep\" is required", nullptr});
    } else if (has_items) {
      const nlohmann::json& list = body["items"];
      if (!list.is_array() || list.empty() || list.size() > kMaxBatchItems) {
        violations.push_back({"/items", "must be an array of 1 to 1000 analysis requests", nullptr});
      } else {
        for (const auto& item : list) items.push_back(item);
      }
    } else {
      const nlohmann::json& base = body.contains("base") ? body["base"] : nlohmann::json();
      const nlohmann::json& sweep = body.contains("sweep") ? body["sweep"] : nlohmann::json();
      if (!base.is_object()) violations.push_back({"/base", "must be an analysis request object", nullptr});
      if (!sweep.is_object() || sweep.empty()) {
        violations.push_back({"/sweep", "must be an object mapping JSON Pointers to arrays of values", nullptr});
      }
      std::vector<std::pair<nlohmann::json::json_pointer, nlohmann::json>> axes;
      std::size_t total = 1;
      if (violations.empty()) {
        for (const auto& [pointer, values] : sweep.items()) {
          const std::string field = api::AppendPointer("/sweep", pointer);
          nlohmann::json::json_pointer p;
          try {
            p = nlohmann::json::json_pointer(pointer);
          } catch (const std::exception&) {
            violations.push_back({field, "must be a JSON Pointer such as /game/pursuer/speed_ft_s", nullptr});
            continue;
          }
          if (pointer.empty()) {
            violations.push_back({field, "must point into the request, not replace it", nullptr});
            continue;
          }
          if (!values.is_array() || values.empty()) {
            violations.push_back({field, "must be a non-empty array of values", nullptr});
            continue;
          }
          total *= values.size();
          if (total > kMaxBatchItems) {
            violations.push_back({"/sweep", "the cartesian product must have at most 1000 items", nullptr});
            break;
          }
          axes.emplace_back(p, values);
        }
      }
      if (violations.empty()) {
        std::vector<std::size_t> index(axes.size(), 0);
        for (std::size_t n = 0; n < total; ++n) {
          nlohmann::json item = base;
          bool ok = true;
          for (std::size_t a = 0; a < axes.size(); ++a) {
            try {
              item[axes[a].first] = axes[a].second[index[a]];
            } catch (const std::exception&) {
              ok = false;
            }
          }
          if (!ok) {
            violations.push_back({"/sweep", "a pointer does not lead into an object of the request", nullptr});
            break;
          }
          items.push_back(std::move(item));
          for (std::size_t a = axes.size(); a-- > 0;) {  // last axis fastest
            if (++index[a] < axes[a].second.size()) break;
            index[a] = 0;
          }
        }
      }
    }
  }
  std::vector<api::AnalysisRequest> requests;
  for (std::size_t i = 0; i < items.size() && violations.size() < 100; ++i) {
    auto r = api::ValidateAnalysisRequest(items[i]);
    if (!r) {
      for (api::Violation v : r.error()) {
        v.field = "/items/" + std::to_string(i) + v.field;
        violations.push_back(std::move(v));
      }
    } else {
      requests.push_back(std::move(r.value()));
    }
  }
  if (!violations.empty()) {
    if (violations.size() > 100) violations.resize(100);
    SendProblemJson(res, api::ValidationProblem(violations));
    return;
  }
  SubmitOutcome::Kind refused = SubmitOutcome::Kind::kQueued;
  auto batch = service_->SubmitBatch(requests, res.get_header_value("X-Request-Id"), &refused);
  if (!batch) {
    if (refused == SubmitOutcome::Kind::kDraining) {
      res.set_header("Retry-After", "5");
      SendProblem(res, 503, "draining", "Service Unavailable", "the service is shutting down");
    } else {
      res.set_header("Retry-After", "1");
      SendProblem(res, 429, "queue-full", "Too Many Requests", "the work queue has no room for this batch; retry later");
    }
    return;
  }
  res.status = 202;
  res.set_header("Location", "/v1/batches/" + batch->id);
  res.set_header("Retry-After", "1");
  SetBody(res, BatchJsonText(*batch), kJson);
}

void HttpServer::GetBatch(const httplib::Request& req, httplib::Response& res) {
  auto batch = service_->GetBatch(req.matches[1]);
  if (!batch) {
    SendProblem(res, 404, "not-found", "Not Found", "no such batch (it may have expired)");
    return;
  }
  SetBody(res, BatchJsonText(*batch), kJson);
}

void HttpServer::BatchResults(const httplib::Request& req, httplib::Response& res) {
  auto batch = service_->GetBatch(req.matches[1]);
  if (!batch) {
    SendProblem(res, 404, "not-found", "Not Found", "no such batch (it may have expired)");
    return;
  }
  if (!HoldStream(res, "streams")) return;
  auto next = std::make_shared<std::size_t>(0);
  // One line per item, in item order, each written once the item is done:
  // {"index", "result_hash", "state", "result"} or {..., "error"}.
  res.set_chunked_content_provider(
      "application/x-ndjson",
      [this, batch, next](std::size_t, httplib::DataSink& sink) {
        if (*next >= batch->items.size() || stopping_) {
          sink.done();
          return true;
        }
        const std::size_t i = (*next)++;
        const BatchItem& item = batch->items[i];
        std::string line = "{\"index\":" + std::to_string(i) + ",\"result_hash\":\"" + item.hash + "\"";
        if (item.cached) {
          line += ",\"state\":\"succeeded\",\"result\":" + item.cached->body;
        } else {
          const OperationSnapshot s = WaitDone(*item.op, Clock::now() + std::chrono::hours(24));
          line += ",\"operation\":\"operations/" + item.op->id() + "\",\"state\":\"";
          line += OperationStateToString(s.state);
          line += "\"";
          if (s.state == OperationState::kSucceeded && s.response) {
            line += ",\"result\":" + *s.response;
          } else if (s.error) {
            line += ",\"error\":" + Dump(*s.error);
          }
        }
        line += "}\n";
        return sink.write(line.data(), line.size());
      },
      [this](bool) { Release(); });
}

}  // namespace pkbarrier::server
