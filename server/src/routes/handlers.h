// The route handlers, one source file per resource; routes/route_table.cc maps paths and
// methods to them. Each answers one request: it reads the request, asks the
// RouteContext's service, and writes the response (problems.h for every error).
#ifndef PKBARRIER_SERVER_ROUTES_HANDLERS_H_
#define PKBARRIER_SERVER_ROUTES_HANDLERS_H_

#include "routes/common.h"

namespace pkbarrier::server {

// routes/analyses.cc: POST /v1/analyses.
void PostAnalysis(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// routes/operations.cc: GET /v1/operations, GET /v1/operations/{id} (?wait=),
// POST /v1/operations/{id}:cancel, GET /v1/operations/{id}/events (SSE).
void ListOperations(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void GetOperation(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void CancelOperation(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void OperationEvents(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// routes/results.cc: GET /v1/results/{hash}.
void GetResult(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// routes/result_exports.cc: GET /v1/results/{hash}/values.nc, /isosurface.ply,
// /isosurface.vtk (api/exports.h).
void GetResultValues(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void GetResultIsosurfacePly(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void GetResultIsosurfaceVtk(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// routes/batches.cc: POST /v1/batches, GET /v1/batches/{id}, POST /v1/batches/{id}:cancel,
// GET /v1/batches/{id}/results, GET /v1/batches/{id}/summary.
void PostBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void GetBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void CancelBatch(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void BatchResults(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
// GET /v1/batches/{id}/summary: one row per item, its swept values and figures of merit
// (JSON, or CSV by Accept: text/csv or ?format=csv).
void BatchSummary(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// routes/health.cc: GET /livez, /readyz, /metrics, /openapi.json.
void Livez(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void Readyz(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void GetMetrics(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void GetOpenApi(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

// routes/static.cc: the dashboard, GET / and /web/{file} (static_assets.h).
void DashboardIndex(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);
void DashboardFile(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ROUTES_HANDLERS_H_
