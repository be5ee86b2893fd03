#include "http_server.h"

#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>

#include "pkbarrier/api/problem.h"
#include "routes/route_table.h"

namespace pkbarrier::server {
namespace {

std::string ValidRequestId(const std::string& given) {
  if (given.empty() || given.size() > 128) return RandomId();
  for (char c : given) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == ':')) return RandomId();
  }
  return given;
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
      metrics_(metrics),
      logger_(logger),
      context_(std::make_unique<RouteContext>(config, service, metrics, std::move(logger), openapi)),
      http_(std::make_unique<httplib::Server>()) {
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
  InstallHooks();
  RegisterRoutes();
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
  context_->SetStopping();
  // stop() does nothing before is_running(): wait for the listener if it is starting.
  if (thread_.joinable()) {
    while (!http_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  http_->stop();
  if (thread_.joinable()) thread_.join();
}

void HttpServer::RegisterRoutes() {
  for (const Route& route : RouteTable()) {
    for (const Endpoint& e : route.endpoints) {
      auto handler = [context = context_.get(), h = e.handler](const httplib::Request& q, httplib::Response& r) {
        h(*context, q, r);
      };
      if (e.method == Method::kGet) {
        http_->Get(route.HttplibPattern(), handler);
      } else {
        http_->Post(route.HttplibPattern(), handler);
      }
    }
  }
}

void HttpServer::InstallHooks() {
  httplib::Server& s = *http_;
  const std::size_t max_body_bytes = config_.max_body_bytes;

  s.set_pre_routing_handler([max_body_bytes](const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Request-Id", ValidRequestId(req.get_header_value("X-Request-Id")));
    res.set_header("Access-Control-Allow-Origin", "*");
    res.set_header("Access-Control-Expose-Headers", "Location, ETag, Retry-After, X-Request-Id, Preference-Applied");
    if (req.method == "OPTIONS") {
      const Route* route = FindRoute(req.path);
      const std::string allow = route ? route->Allow() : "GET, POST, OPTIONS";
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
      SendProblem(res, problems::LengthRequired());
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string encoding = req.get_header_value("Content-Encoding");
    if (!encoding.empty() && encoding != "identity") {
      SendProblem(res, problems::UnsupportedEncoding());
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("Content-Length")) {
      const std::string cl = req.get_header_value("Content-Length");
      char* end = nullptr;
      const unsigned long long n = std::strtoull(cl.c_str(), &end, 10);
      if (cl.empty() || *end != '\0' || n > max_body_bytes) {
        SendProblem(res, problems::PayloadTooLarge(max_body_bytes));
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  s.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
    // A handler already answered: a body, or (response_body.h) a body provider.
    if (!res.body.empty() || res.content_provider_) return httplib::Server::HandlerResponse::Unhandled;
    if (res.status == 404) {
      const Route* route = FindRoute(req.path);
      SendProblem(res, route ? problems::MethodNotAllowed(req.method, route->Allow()) : problems::NoSuchResource());
    } else if (res.status == 413) {
      SendProblem(res, problems::PayloadTooLarge());
    } else {
      SendProblem(res, problems::HttpError(res.status));
    }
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
    SendProblem(res, problems::HandlerException(res.get_header_value("X-Request-Id")));
  });

  s.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    const Route* matched = FindRoute(req.path);
    const std::string route = matched ? matched->path_template : "unmatched";
    metrics_->CountHttpRequest(route, req.method, res.status);
    // Successful reads of the quiet routes (results, probes, scrapes, the dashboard) are
    // logged at debug (they are counted in pkbarrier_http_requests_total); everything else
    // at info. A synchronous log line per cached-result read cost about a fifth of the
    // throughput of that path.
    const bool quiet = matched && matched->quiet && res.status < 400 && (req.method == "GET" || req.method == "HEAD");
    const spdlog::level::level_enum level = quiet ? spdlog::level::debug : spdlog::level::info;
    if (!logger_->should_log(level)) return;
    logger_->log(level, Dump({{"event", "http_request"}, {"method", req.method}, {"route", route}, {"path", req.path},
                              {"status", res.status}, {"request_id", res.get_header_value("X-Request-Id")},
                              {"remote", req.remote_addr}}));
  });
}

}  // namespace pkbarrier::server
