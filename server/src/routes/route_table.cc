#include "routes/route_table.h"

#include "routes/handlers.h"

namespace pkbarrier::server {
namespace {

// The columns of the table: what a parameter may not contain besides '/', HEAD, logging.
constexpr char kSegment[] = "";        // any character but '/'
constexpr char kNoColon[] = ":";       // an operation or batch id stops before ":cancel"
constexpr bool kHead = true, kNoHead = false;
constexpr bool kQuiet = true, kLogged = false;
constexpr bool kOnWorker = true;
// The scope each endpoint needs when the service has tokens.
const std::optional<Scope> kPublic = std::nullopt, kRead = Scope::kRead, kSubmit = Scope::kSubmit;

}  // namespace

const char* MethodToString(Method method) { return method == Method::kGet ? "GET" : "POST"; }

const std::vector<Route>& RouteTable() {
  static const std::vector<Route> table = {
      {"/v1/analyses", {{Method::kPost, PostAnalysis, kSubmit}}, kSegment, kNoHead, kLogged},
      {"/v1/operations", {{Method::kGet, ListOperations, kRead}}, kSegment, kNoHead, kLogged},
      {"/v1/operations/{id}", {{Method::kGet, GetOperation, kRead}}, kNoColon, kNoHead, kLogged},
      {"/v1/operations/{id}:cancel", {{Method::kPost, CancelOperation, kSubmit}}, kNoColon, kNoHead, kLogged},
      {"/v1/operations/{id}/events", {{Method::kGet, OperationEvents, kRead}}, kNoColon, kNoHead, kLogged},
      {"/v1/results/{hash}", {{Method::kGet, GetResult, kRead}}, kSegment, kHead, kQuiet},
      {"/v1/results/{hash}/values.nc", {{Method::kGet, GetResultValues, kRead}}, kSegment, kHead, kLogged},
      {"/v1/results/{hash}/isosurface.ply", {{Method::kGet, GetResultIsosurfacePly, kRead}}, kSegment, kHead, kLogged},
      {"/v1/results/{hash}/isosurface.vtk", {{Method::kGet, GetResultIsosurfaceVtk, kRead}}, kSegment, kHead, kLogged},
      {"/v1/batches", {{Method::kPost, PostBatch, kSubmit}}, kSegment, kNoHead, kLogged},
      {"/v1/batches/{id}", {{Method::kGet, GetBatch, kRead}}, kNoColon, kNoHead, kLogged},
      {"/v1/batches/{id}:cancel", {{Method::kPost, CancelBatch, kSubmit}}, kNoColon, kNoHead, kLogged},
      {"/v1/batches/{id}/results", {{Method::kGet, BatchResults, kRead}}, kNoColon, kNoHead, kLogged},
      {"/v1/batches/{id}/summary", {{Method::kGet, BatchSummary, kRead}}, kNoColon, kNoHead, kLogged},
      {"/livez", {{Method::kGet, Livez, kPublic}}, kSegment, kHead, kQuiet, kOnWorker},
      {"/readyz", {{Method::kGet, Readyz, kPublic}}, kSegment, kHead, kQuiet, kOnWorker},
      {"/metrics", {{Method::kGet, GetMetrics, kRead}}, kSegment, kHead, kQuiet, kOnWorker},
      {"/openapi.json", {{Method::kGet, GetOpenApi, kRead}}, kSegment, kHead, kQuiet},
      {"/", {{Method::kGet, DashboardIndex, kPublic}}, kSegment, kHead, kQuiet},
      {"/web/{file}", {{Method::kGet, DashboardFile, kPublic}}, kSegment, kHead, kQuiet},
  };
  return table;
}

const Route* FindRoute(const std::string& path, bool worker_role) {
  for (const Route& r : RouteTable()) {
    if (r.Matches(path)) return worker_role && !r.on_worker ? nullptr : &r;
  }
  return nullptr;
}

std::string Route::Allow() const {
  std::string allow;
  for (const Endpoint& e : endpoints) {
    allow += MethodToString(e.method);
    allow += ", ";
    if (e.method == Method::kGet && head) allow += "HEAD, ";
  }
  return allow + "OPTIONS";
}

bool Route::AllowsMethod(const std::string& method) const {
  return method == "OPTIONS" || EndpointFor(method) != nullptr;
}

const Endpoint* Route::EndpointFor(const std::string& method) const {
  for (const Endpoint& e : endpoints) {
    if (method == MethodToString(e.method) || (method == "HEAD" && e.method == Method::kGet && head)) return &e;
  }
  return nullptr;
}

std::string Route::HttplibPattern() const {
  std::string pattern;
  for (std::size_t j = 0; j < path_template.size(); ++j) {
    const char c = path_template[j];
    if (c == '{') {
      j = path_template.find('}', j);
      pattern += "([^/" + exclude + "]+)";
    } else if (std::string("\\^$.|?*+()[]{}").find(c) != std::string::npos) {
      pattern += '\\';
      pattern += c;
    } else {
      pattern += c;
    }
  }
  return pattern;
}

bool Route::Matches(const std::string& path) const {
  const std::string& t = path_template;
  std::size_t i = 0, j = 0;
  while (j < t.size()) {
    if (t[j] == '{') {
      j = t.find('}', j) + 1;
      const std::size_t start = i;
      while (i < path.size() && path[i] != '/' && exclude.find(path[i]) == std::string::npos) ++i;
      if (i == start) return false;
    } else {
      if (i >= path.size() || path[i] != t[j]) return false;
      ++i;
      ++j;
    }
  }
  return i == path.size();
}

}  // namespace pkbarrier::server
