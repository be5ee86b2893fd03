#include "http_server.h"

#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <optional>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "pkbarrier/api/problem.h"
#include "request_stream.h"
#include "routes/route_table.h"
#include "store/redis_connection.h"

namespace pkbarrier::server {
namespace {

constexpr char kExposedHeaders[] = "Location, ETag, Retry-After, X-Request-Id, Preference-Applied, WWW-Authenticate";
// Every method some route has, for OPTIONS * (RFC 9110 §9.3.7).
constexpr char kServerAllow[] = "GET, HEAD, POST, OPTIONS";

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

HeadLimits HeadLimitsOf(const ServerConfig& config) {
  HeadLimits limits;
  limits.max_head_bytes = config.max_header_bytes;
  limits.max_header_fields = config.max_header_fields;
  limits.max_body_bytes = config.max_body_bytes;
  return limits;
}

// httplib binds with SO_REUSEPORT by default: a second server on a port in use then binds
// too, and the kernel splits the connections between the two processes. SO_REUSEADDR
// only (a restart still binds while old connections are in TIME_WAIT).
void ReuseAddressOnly(socket_t sock) {
  const int yes = 1;
  ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
}

// Why `host`:`port` cannot be bound, found by trying as httplib does (its bind reports
// only failure): e.g. "Address already in use".
std::string BindError(const std::string& host, int port) {
  addrinfo hints{}, *found = nullptr;
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found); rc != 0) {
    return ::gai_strerror(rc);
  }
  std::string error = "unknown error";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    ReuseAddressOnly(fd);
    error = ::bind(fd, a->ai_addr, a->ai_addrlen) == 0 ? "bound by a retry (a transient failure)" : std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return error;
}

// The packaged httplib runs each accepted connection's task on its task queue: this one
// runs it at once on the accepting thread, where it only hands the socket to the reactor.
class RunAtOnce : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

// The answer the reactor writes itself: a complete response that closes the connection,
// with the headers every answer has (request id, CORS).
std::string RawResponse(const Problem& problem, const std::string& request_id) {
  const std::string body = Dump(problem.document);
  std::string head = "HTTP/1.1 " + std::to_string(problem.status()) + " " + problem.document.value("title", "Error") +
                     "\r\nContent-Type: " + kProblemJson + "\r\nContent-Length: " + std::to_string(body.size()) +
                     "\r\nConnection: close\r\nX-Request-Id: " + request_id +
                     "\r\nAccess-Control-Allow-Origin: *\r\nAccess-Control-Expose-Headers: " + kExposedHeaders + "\r\n";
  for (const auto& [name, value] : problem.headers) {
    if (name != "Connection") head += name + ": " + value + "\r\n";
  }
  return head + "\r\n" + body;
}

// The 401 or 403 problem when the service has tokens and the request may not reach
// `endpoint` (access_tokens.h); nullopt when it may.
std::optional<Problem> AccessRefusal(const RouteContext& context, const Endpoint& endpoint, const httplib::Request& req) {
  if (context.tokens().empty() || !endpoint.scope) return std::nullopt;
  const AccessTokens::Presented presented = context.tokens().Identify(req.get_header_value("Authorization"));
  if (!presented.caller) return problems::Unauthorized(presented.token_given);
  if (!presented.caller->Has(*endpoint.scope)) return problems::MissingScope(ScopeToString(*endpoint.scope));
  return std::nullopt;
}

}  // namespace

// httplib's server, with its connections served by the reactor.
class HttpServer::Httplib : public httplib::Server {
 public:
  void set_reactor(ConnectionReactor* reactor) { reactor_ = reactor; }
  // httplib's request parser, routing and response writer, on one framed request.
  bool Process(httplib::Stream& stream, bool close, bool* closed_by_client) {
    return process_request(stream, close, *closed_by_client, nullptr);
  }

 private:
  // Called by httplib's accept loop for each accepted socket (on the accepting thread).
  bool process_and_close_socket(socket_t sock) override {
    reactor_->Adopt(sock);
    return true;
  }
  ConnectionReactor* reactor_ = nullptr;
};

HttpServer::HttpServer(const ServerConfig& config, AnalysisService* service, Metrics* metrics,
                       std::shared_ptr<spdlog::logger> logger, OpenApiProvider openapi, AccessTokens tokens)
    : config_(config),
      metrics_(metrics),
      logger_(logger),
      context_(std::make_unique<RouteContext>(config, service, metrics, std::move(logger), openapi, std::move(tokens))),
      http_(std::make_unique<Httplib>()) {
  http_->new_task_queue = [] { return new RunAtOnce; };
  http_->set_socket_options(ReuseAddressOnly);
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle's algorithm
  // holds the body's last segment until the client's delayed ACK (~40 ms per response on
  // a keep-alive connection). The reactor sets it on every connection.
  http_->set_tcp_nodelay(true);
  // What httplib writes in Keep-Alive: headers; the reactor enforces both.
  http_->set_keep_alive_timeout(config_.keep_alive_s);
  http_->set_keep_alive_max_count(1000);
  http_->set_payload_max_length(config_.max_body_bytes);
  InstallHooks();
  RegisterRoutes();

  ReactorOptions options;
  options.limits = HeadLimitsOf(config_);
  options.max_connections = config_.max_connections;
  options.worker_threads = static_cast<std::size_t>(config_.http_threads);
  options.max_requests_per_connection = 1000;
  options.request_timeout = std::chrono::duration_cast<ReactorClock::duration>(
      std::chrono::duration<double>(config_.request_timeout_s));
  options.keep_alive = std::chrono::seconds(config_.keep_alive_s);
  reactor_ = std::make_unique<ConnectionReactor>(
      options, [this](Connection& c, bool close) { return Serve(c, close); },
      [this](const Refusal& r) { return Refuse(r); });
  http_->set_reactor(reactor_.get());
  const ConnectionReactor* reactor = reactor_.get();
  metrics_->AddGauge("pkbarrier_http_connections", "Open client connections (reading a request, idle or answered).",
                     [reactor] { return static_cast<double>(reactor->open()); });
  metrics_->AddGauge("pkbarrier_http_connections_idle", "Keep-alive connections waiting for their next request.",
                     [reactor] { return static_cast<double>(reactor->idle()); });
  metrics_->AddGauge("pkbarrier_http_connections_busy", "Connections whose request an HTTP thread answers.",
                     [reactor] { return static_cast<double>(reactor->busy()); });
  const RouteContext* context = context_.get();
  metrics_->AddGauge("pkbarrier_http_threads_held",
                     "HTTP threads held by long-polls and event streams (at most half of them; beyond, a "
                     "long-poll answers at once and a stream is refused with 503).",
                     [context] { return static_cast<double>(context->held()); });
  metrics_->AddCounter("pkbarrier_http_connections_accepted_total", "Client connections accepted since start.",
                       [reactor] { return static_cast<double>(reactor->accepted_total()); });
  metrics_->AddCounter("pkbarrier_http_connections_refused_total",
                       "Connections refused at once (503) because max_connections were open and none was idle.",
                       [reactor] { return static_cast<double>(reactor->refused_total()); });
  metrics_->AddCounter("pkbarrier_http_idle_connections_closed_total",
                       "Idle keep-alive connections closed to make room for a new connection.",
                       [reactor] { return static_cast<double>(reactor->evicted_idle_total()); });
  metrics_->AddCounter("pkbarrier_http_request_timeouts_total",
                       "Requests answered 408 because their head and body did not arrive in time.",
                       [reactor] { return static_cast<double>(reactor->timeouts_total()); });
}

HttpServer::~HttpServer() { Stop(); }

int HttpServer::Bind() {
  if (config_.port == 0) {
    port_ = http_->bind_to_any_port(config_.host);
  } else {
    port_ = http_->bind_to_port(config_.host, config_.port) ? config_.port : -1;
  }
  if (port_ > 0) {
    WidenListenBacklog(port_);
  } else {
    bind_error_ = BindError(config_.host, config_.port);
  }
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
  reactor_->Stop();
}

AfterAnswer HttpServer::Serve(Connection& connection, bool close) {
  RequestStream stream(connection, std::chrono::seconds(10));
  ServedRequest served(connection, stream);
  bool closed_by_client = false;
  const bool ok = http_->Process(stream, close, &closed_by_client);
  if (!ok || stream.failed()) return AfterAnswer::kAbort;
  if (close || closed_by_client || served.close_after_answer()) return AfterAnswer::kClose;
  return AfterAnswer::kKeepOpen;
}

std::string HttpServer::Refuse(const Refusal& refusal) {
  const RequestFrame& frame = *refusal.frame;
  std::optional<Problem> problem;
  switch (refusal.reason) {
    case Refusal::Reason::kHead:
      problem = problems::RequestHeadRefused(refusal.head_error, HeadLimitsOf(config_), frame.method);
      break;
    case Refusal::Reason::kRequestTimeout: problem = problems::RequestTimeout(config_.request_timeout_s); break;
    case Refusal::Reason::kTooManyConnections: problem = problems::TooManyConnections(config_.max_connections); break;
  }
  const std::string request_id = RandomId();
  std::string bytes = RawResponse(*problem, request_id);
  const Connection& c = *refusal.connection;
  LogAccess({frame.method, frame.target.substr(0, frame.target.find('?')), request_id, c.remote_addr,
             problem->status(), c.request_start, bytes.size()});
  return bytes;
}

void HttpServer::LogAccess(const Access& a) {
  const Route* matched = FindRoute(a.path, config_.worker_role);
  const std::string route = matched ? matched->path_template : "unmatched";
  // Label values stay few: a method no route has is "OTHER" (the log line has it as sent).
  const bool known = a.method == "GET" || a.method == "HEAD" || a.method == "POST" || a.method == "OPTIONS";
  metrics_->CountHttpRequest(route, known ? a.method : "OTHER", a.status);
  // Successful reads of the quiet routes (results, probes, scrapes, the dashboard) are
  // logged at debug (they are counted in pkbarrier_http_requests_total); everything else
  // at info. A synchronous log line per cached-result read cost about a fifth of the
  // throughput of that path.
  const bool quiet = matched && matched->quiet && a.status < 400 && (a.method == "GET" || a.method == "HEAD");
  const spdlog::level::level_enum level = quiet ? spdlog::level::debug : spdlog::level::info;
  if (!logger_->should_log(level)) return;
  const double ms = std::chrono::duration<double, std::milli>(ReactorClock::now() - a.start).count();
  logger_->log(level, Dump({{"event", "http_request"}, {"method", a.method}, {"route", route}, {"path", a.path},
                            {"status", a.status}, {"request_id", a.request_id}, {"remote", a.remote},
                            {"duration_ms", std::round(ms * 1000.0) / 1000.0}, {"response_bytes", a.response_bytes}}));
}

void HttpServer::RegisterRoutes() {
  for (const Route& route : RouteTable()) {
    if (config_.worker_role && !route.on_worker) continue;  // `pkbarrier worker`: probes and metrics only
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

  const RouteContext* context = context_.get();
  s.set_pre_routing_handler([max_body_bytes, context](const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Request-Id", ValidRequestId(req.get_header_value("X-Request-Id")));
    res.set_header("Access-Control-Allow-Origin", "*");
    res.set_header("Access-Control-Expose-Headers", kExposedHeaders);
    if (req.version == "HTTP/1.1" && req.get_header_value_count("Host") != 1) {
      SendProblem(res, problems::BadHost(req.get_header_value_count("Host")));
      return httplib::Server::HandlerResponse::Handled;
    }
    const Route* route = FindRoute(req.path, context->config().worker_role);
    if (req.method == "OPTIONS") {
      if (route == nullptr && req.path != "*") {
        SendProblem(res, problems::NoSuchResource());
        return httplib::Server::HandlerResponse::Handled;
      }
      const std::string allow = route ? route->Allow() : kServerAllow;
      res.status = 204;
      res.set_header("Allow", allow);
      res.set_header("Access-Control-Allow-Methods", allow);
      res.set_header("Access-Control-Allow-Headers", "Content-Type, Prefer, If-None-Match, X-Request-Id, Authorization");
      res.set_header("Access-Control-Max-Age", "600");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (route == nullptr) {
      SendProblem(res, problems::NoSuchResource());
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!route->AllowsMethod(req.method)) {
      SendProblem(res, problems::MethodNotAllowed(req.method, route->Allow()));
      return httplib::Server::HandlerResponse::Handled;
    }
    if (const std::optional<Problem> refused = AccessRefusal(*context, *route->EndpointFor(req.method), req)) {
      SendProblem(res, *refused);
      return httplib::Server::HandlerResponse::Handled;
    }
    // Refuse bodies we would not read safely, before reading them (the payload limit of
    // cpp-httplib checks only Content-Length). The reactor did not read such a body
    // either: the connection closes after the answer.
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

  s.set_error_handler(httplib::Server::HandlerWithResponse([context](const httplib::Request& req,
                                                                    httplib::Response& res) {
    // A handler already answered: a body, or (response_body.h) a body provider.
    if (!res.body.empty() || res.content_provider_) return httplib::Server::HandlerResponse::Unhandled;
    if (res.status == 404) {
      const Route* route = FindRoute(req.path, context->config().worker_role);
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
    } catch (const store::RedisError& e) {
      // The distributed store cannot be reached: nothing was lost, the client retries.
      logger_->warn(Dump({{"event", "store_unavailable"}, {"path", req.path}, {"error", e.what()},
                          {"request_id", res.get_header_value("X-Request-Id")}}));
      SendProblem(res, problems::StoreUnavailable());
      return;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    logger_->error(Dump({{"event", "handler_exception"}, {"path", req.path}, {"what", what},
                         {"request_id", res.get_header_value("X-Request-Id")}}));
    SendProblem(res, problems::HandlerException(res.get_header_value("X-Request-Id")));
  });

  // Runs just before the status line is written: an answer that says Connection: close
  // (its problem left a body unread, or httplib closes) is its connection's last.
  s.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.get_header_value("Connection") == "close") {
      if (ServedRequest* served = ServedRequest::Current()) served->CloseAfterAnswer();
    }
  });

  s.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    const ServedRequest* served = ServedRequest::Current();
    LogAccess({req.method, req.path, res.get_header_value("X-Request-Id"), req.remote_addr, res.status,
               served ? served->start() : ReactorClock::now(), served ? served->response_bytes() : 0});
  });
}

}  // namespace pkbarrier::server
