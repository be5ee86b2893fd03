// The one route table of the service: each route's path template (the OpenAPI path, also
// the `route` label of the metrics and access logs), its methods and handlers, and how
// its successful reads are logged, and the scope each endpoint needs when the service has
// access tokens (access_tokens.h). It drives the httplib registration (the path pattern
// is made from the template), the Allow header (405 and OPTIONS) and the route labels.
//
// Thread-safety: the table is built once (a thread-safe static) and then only read.
#ifndef PKBARRIER_SERVER_ROUTES_ROUTE_TABLE_H_
#define PKBARRIER_SERVER_ROUTES_ROUTE_TABLE_H_

#include <optional>
#include <string>
#include <vector>

#include "access_tokens.h"
#include "routes/common.h"

namespace pkbarrier::server {

using Handler = void (*)(const RouteContext&, const httplib::Request&, httplib::Response&);

enum class Method { kGet, kPost };
const char* MethodToString(Method method);

struct Endpoint {
  Method method;
  Handler handler;
  // The scope a bearer token needs for it when tokens are configured (HEAD: GET's);
  // nullopt: public (probes, the dashboard), no token needed.
  std::optional<Scope> scope;
};

struct Route {
  // "{name}" matches one or more characters other than '/' and those in `exclude`.
  std::string path_template;
  std::vector<Endpoint> endpoints;
  std::string exclude;
  // GET also answers HEAD (httplib serves HEAD with the GET handler); listed in Allow.
  bool head = false;
  // Successful GET/HEAD are logged at debug, not info (reads of results, probes, scrapes
  // and the dashboard: a synchronous log line per read costs throughput).
  bool quiet = false;
  // Served by `pkbarrier worker` too (the probes and the metrics); the rest only by serve.
  bool on_worker = false;

  // "GET, HEAD, OPTIONS": the methods, then HEAD where it applies, then OPTIONS.
  std::string Allow() const;
  // Whether `method` is one of Allow()'s.
  bool AllowsMethod(const std::string& method) const;
  // The endpoint that answers `method` (HEAD: the GET one), or nullptr (OPTIONS, or a
  // method not allowed).
  const Endpoint* EndpointFor(const std::string& method) const;
  // The std::regex pattern httplib matches the whole path against; "{name}" is a group.
  std::string HttplibPattern() const;
  // Whether `path` matches the template (by hand: std::regex cost several microseconds
  // per request in the access log and metrics of the hot GET /v1/results path).
  bool Matches(const std::string& path) const;
};

const std::vector<Route>& RouteTable();

// The route whose template `path` matches, or nullptr.
// `worker_role`: `pkbarrier worker`, which has only the routes marked on_worker.
const Route* FindRoute(const std::string& path, bool worker_role = false);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ROUTES_ROUTE_TABLE_H_
