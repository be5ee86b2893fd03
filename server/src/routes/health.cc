// The service's own resources: GET /livez, /readyz (503 while draining or with a full
// queue), /metrics (Prometheus text) and /openapi.json.
#include "response_body.h"
#include "routes/handlers.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {

void Livez(const RouteContext&, const httplib::Request&, httplib::Response& res) {
  SetBody(res, "{\"status\":\"ok\"}", kJson);
}

void Readyz(const RouteContext& ctx, const httplib::Request&, httplib::Response& res) {
  if (ctx.service().draining()) {
    SendProblem(res, problems::Draining());
  } else if (ctx.service().cache().CannotStore()) {
    SendProblem(res, problems::StoreUnavailable());
  } else if (!ctx.service().Ready()) {
    SendProblem(res, problems::NotReadyQueueFull());
  } else {
    SetBody(res, "{\"status\":\"ready\"}", kJson);
  }
}

void GetMetrics(const RouteContext& ctx, const httplib::Request&, httplib::Response& res) {
  SetBody(res, ctx.metrics().Render(), Metrics::kContentType);
}

void GetOpenApi(const RouteContext& ctx, const httplib::Request&, httplib::Response& res) {
  if (ctx.openapi_provider() == nullptr) {
    SendProblem(res, problems::NoOpenApiDocument());
    return;
  }
  SetBody(res, std::string(ctx.openapi_provider()()), kJson);
}

}  // namespace pkbarrier::server
