// GET /v1/results/{hash}/values.nc, /isosurface.ply, /isosurface.vtk: a cached
// capture_region result as a file analysis tools open directly (api/exports.h), made on
// each request from the result's document and, for NetCDF, its value function (weak ETag:
// the same content, but bytes that depend on the netCDF library's version; immutable).
#include <memory>
#include <string>
#include <utility>

#include "pkbarrier/api/exports.h"
#include "response_body.h"
#include "routes/handlers.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {
namespace {

using nlohmann::json;

// The value function of the result `hash` (its document `document`), or nothing: kept beside
// the result itself (in memory, or in the store's blob), or beside the capture_region it
// depends on. *request: that capture_region's request when it is not `hash` itself (the one
// to POST when neither is kept).
api::ValueFunctionIntermediate FindValueFunction(const RouteContext& ctx, const CachedResult& result,
                                                 const std::string& hash, const json& document, json* request) {
  if (!std::holds_alternative<std::monostate>(result.intermediates.value_function)) {
    return result.intermediates.value_function;
  }
  const api::AnalysisIntermediates own = ctx.service().ReadIntermediates(hash, api::IntermediateSlot::kValueFunction);
  if (own.Has(api::IntermediateSlot::kValueFunction)) return own.value_function;
  for (const api::ValueFunctionSource& source : api::ValueFunctionSources(document, hash)) {
    if (source.hash == hash) continue;
    *request = source.request;
    const api::AnalysisIntermediates found =
        ctx.service().ReadIntermediates(source.hash, api::IntermediateSlot::kValueFunction);
    if (found.Has(api::IntermediateSlot::kValueFunction)) return found.value_function;
  }
  return {};
}

void SendExport(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res, api::ExportFormat format) {
  const std::string hash = req.matches[1];
  if (!IsResultHash(hash)) {
    SendProblem(res, problems::NotAResultHash());
    return;
  }
  const auto result = ctx.service().ReadResult(hash);
  if (!result) {
    SendProblem(res, problems::NoSuchResult());
    return;
  }
  const json document = api::ParseForExport(result->body, format);  // without the members it does not read
  if (auto refusal = api::CheckExportable(document, format)) {
    SendProblem(res, problems::ExportUnavailable(*refusal, format, hash));
    return;
  }
  // The file exists (or existed: a client holding its ETag has it even when the value
  // function is gone since).
  const std::string etag = "W/\"" + hash + "/" + api::ExportFileName(format) + "\"";
  const std::string inm = req.get_header_value("If-None-Match");
  if (!inm.empty() && (inm == "*" || inm.find(etag.substr(2)) != std::string::npos)) {  // weak comparison
    res.set_header("ETag", etag);
    res.set_header("Cache-Control", "public, max-age=31536000, immutable");
    res.status = 304;
    return;
  }
  json request;  // null unless the value function belongs to another request
  const api::ValueFunctionIntermediate value_function =
      api::ExportReadsValueFunction(format) ? FindValueFunction(ctx, *result, hash, document, &request)
                                            : api::ValueFunctionIntermediate{};
  auto file = api::ExportResult(document, hash, value_function, format);
  if (!file) {
    SendProblem(res, problems::ExportUnavailable(file.error(), format, hash, request));
    return;
  }
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "public, max-age=31536000, immutable");
  res.set_header("Content-Disposition",
                 "attachment; filename=\"" + hash.substr(0, 16) + "-" + api::ExportFileName(format) + "\"");
  SetBody(res, std::make_shared<const std::string>(std::move(file).value()), api::ExportContentType(format));
}

}  // namespace

void GetResultValues(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  SendExport(ctx, req, res, api::ExportFormat::kNetcdf);
}

void GetResultIsosurfacePly(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  SendExport(ctx, req, res, api::ExportFormat::kPly);
}

void GetResultIsosurfaceVtk(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  SendExport(ctx, req, res, api::ExportFormat::kVtk);
}

}  // namespace pkbarrier::server
