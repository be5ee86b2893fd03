// What a result offers as a file, and which writer makes it (api/exports.h; the writers are
// netcdf_export.cc and mesh_export.cc).
#include "pkbarrier/api/exports.h"

#include <set>
#include <string>
#include <utility>

#include "export_writers.h"
#include "pkbarrier/api/resolved_analysis.h"
#include "pkbarrier/api/validation.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

std::string StringMember(const json& document, const char* key) {
  return document.is_object() && document.contains(key) && document.at(key).is_string()
             ? document.at(key).get<std::string>()
             : std::string();
}

}  // namespace

const char* ExportFormatToString(ExportFormat format) {
  switch (format) {
    case ExportFormat::kNetcdf: return "netcdf";
    case ExportFormat::kPly: return "ply";
    case ExportFormat::kVtk: return "vtk";
  }
  return "netcdf";
}

bool StringToExportFormat(const std::string& name, ExportFormat* format) {
  for (ExportFormat f : {ExportFormat::kNetcdf, ExportFormat::kPly, ExportFormat::kVtk}) {
    if (name == ExportFormatToString(f)) {
      *format = f;
      return true;
    }
  }
  return false;
}

const char* ExportFileName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kNetcdf: return "values.nc";
    case ExportFormat::kPly: return "isosurface.ply";
    case ExportFormat::kVtk: return "isosurface.vtk";
  }
  return "values.nc";
}

const char* ExportContentType(ExportFormat format) {
  switch (format) {
    case ExportFormat::kNetcdf: return "application/x-netcdf";
    case ExportFormat::kPly: return "application/octet-stream";
    case ExportFormat::kVtk: return "text/plain; charset=us-ascii";
  }
  return "application/octet-stream";
}

bool ExportReadsValueFunction(ExportFormat format) { return format == ExportFormat::kNetcdf; }

const char* ExportRefusalReasonToString(ExportRefusalReason reason) {
  switch (reason) {
    case ExportRefusalReason::kNotACaptureRegion: return "not_a_capture_region";
    case ExportRefusalReason::kStatusNotOk: return "status_not_ok";
    case ExportRefusalReason::kNoIsosurface: return "no_isosurface";
    case ExportRefusalReason::kValueFunctionUnavailable: return "value_function_unavailable";
  }
  return "not_a_capture_region";
}

json ParseForExport(std::string_view body, ExportFormat format) {
  static const std::set<std::string> kRead = {"kind", "status", "message", "model", "request",
                                              "game", "time",   "grid",    "slice_speeds"};
  const bool mesh = format != ExportFormat::kNetcdf;
  return json::parse(body, [mesh](int depth, json::parse_event_t event, json& parsed) {
    if (depth != 1 || event != json::parse_event_t::key) return true;
    const std::string& key = parsed.get_ref<const std::string&>();
    return kRead.count(key) > 0 || (mesh && key == "isosurface");
  });
}

std::optional<ExportRefusal> CheckExportable(const json& document, ExportFormat format) {
  const std::string kind = StringMember(document, "kind");
  if (kind != "capture_region") {
    std::string detail = "only capture_region results have a value function and an isosurface to export; this result "
                         "is of kind " + (kind.empty() ? std::string("(none)") : kind);
    if (kind == "simulate") {
      detail += " (the value function of its optimal strategies is the capture_region result of the same game and "
                "computation: submit that request and export its result)";
    }
    return ExportRefusal{ExportRefusalReason::kNotACaptureRegion, detail};
  }
  const std::string status = StringMember(document, "status");
  if (status != "ok") {
    return ExportRefusal{ExportRefusalReason::kStatusNotOk,
                         "the result's status is " + status + " (" + StringMember(document, "message") +
                             "): the solve did not finish, so it has no value function or isosurface to export"};
  }
  if (format != ExportFormat::kNetcdf && !document.contains("isosurface")) {
    return ExportRefusal{ExportRefusalReason::kNoIsosurface,
                         "the result was computed without its isosurface (output.isosurface false): submit the request "
                         "with output.isosurface true (the default) and export that result; its value function is "
                         "available as values.nc"};
  }
  return std::nullopt;
}

Expected<std::string, ExportRefusal> ExportResult(const json& document, const std::string& hash,
                                                  const ValueFunctionIntermediate& value_function, ExportFormat format) {
  if (auto refusal = CheckExportable(document, format)) return MakeUnexpected(std::move(*refusal));
  if (format == ExportFormat::kNetcdf) {
    if (std::holds_alternative<std::monostate>(value_function)) {
      return MakeUnexpected(ExportRefusal{
          ExportRefusalReason::kValueFunctionUnavailable,
          "the value function behind this result is no longer kept: the cache and the store keep it beside a "
          "capture_region result while they have room and drop it before the result's document; computing the "
          "capture_region request with the default outputs again brings it back"});
    }
    return exports::WriteNetcdf(document, hash, value_function);
  }
  const exports::Mesh mesh = exports::MeshOf(document.at("isosurface"));
  exports::MeshInfo info;
  info.hash = hash;
  info.model = document.contains("model") ? StringMember(document, "model") : "constant_velocity";
  return format == ExportFormat::kPly ? exports::WritePly(mesh, info) : exports::WriteVtk(mesh, info);
}

std::vector<ValueFunctionSource> ValueFunctionSources(const json& document, const std::string& hash) {
  if (CheckExportable(document, ExportFormat::kNetcdf)) return {};
  const json request = document.contains("request") ? document.at("request") : json::object();
  std::vector<ValueFunctionSource> sources = {{hash, request}};
  const ValidationResult resolved = ValidateAnalysisRequest(request);
  if (!resolved) return sources;
  for (const Dependency& d : DependenciesOf(*resolved.value())) {
    if (d.slot == IntermediateSlot::kValueFunction && d.analysis->hash() != hash) {
      sources.push_back({d.analysis->hash(), d.analysis->canonical()});
    }
  }
  return sources;
}

}  // namespace pkbarrier::api
