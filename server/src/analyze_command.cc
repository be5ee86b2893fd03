#include "analyze_command.h"

#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "config.h"
#include "exit_codes.h"
#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/exports.h"
#include "pkbarrier/api/json_document.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/run_context.h"
#include "problems.h"
#include "progress_line.h"

namespace pkbarrier::cli {
namespace {

// Reads at most limit + 1 bytes (enough to tell that the input is too large).
std::string ReadLimited(std::istream& in, std::size_t limit) {
  std::string body;
  char buffer[65536];
  while (body.size() <= limit) {
    in.read(buffer, sizeof buffer);
    if (in.gcount() <= 0) break;
    body.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  if (body.size() > limit + 1) body.resize(limit + 1);
  return body;
}

// The checks of --format against the request, before it runs: the exports are of
// capture_region results, the meshes of ones with their isosurface.
std::vector<api::Violation> ExportViolations(const api::ResolvedAnalysis& request, api::ExportFormat format) {
  const std::string flag = std::string("--format ") + api::ExportFormatToString(format);
  if (request.kind() != api::AnalysisKind::kCaptureRegion) {
    return {{"/kind", flag + " exports a capture_region result (this request is of kind " +
                          api::AnalysisKindToString(request.kind()) + ")", nullptr}};
  }
  if (format != api::ExportFormat::kNetcdf && !request.request().capture_region.isosurface) {
    return {{"/output/isosurface", flag + " writes the isosurface: it needs output.isosurface true (the default)",
             nullptr}};
  }
  return {};
}

// Writes `text` to `path` through a temporary file renamed into place (a reader never sees a
// half-written result). False, with the reason in *error, when it cannot.
bool WriteFileAtomically(const std::string& path, const std::string& text, std::string* error) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file || !(file << text) || !file.flush()) {
      *error = std::strerror(errno);
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

int BadInput(const std::vector<api::Violation>& violations, std::ostream& out, std::ostream& err) {
  for (const api::Violation& v : violations) {
    err << "pkbarrier: invalid request: " << api::FormatViolation(v) << '\n';
  }
  out << api::DumpJson(api::ValidationProblem(violations)) << '\n';
  return kExitBadInput;
}

// A request over its budget (refused before it runs, or ended by the runtime guard): the
// over-budget problem document on stdout, its detail on stderr, exit 2 (the request asks for
// more than it may have).
int OverBudget(const api::OverBudget& over, std::ostream& out, std::ostream& err) {
  err << "pkbarrier: over budget: " << over.Detail() << '\n';
  out << api::DumpJson(server::problems::OverBudget(over).document) << '\n';
  return kExitBadInput;
}

}  // namespace

int RunAnalyzeCommand(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
                      std::ostream& err) {
  std::string path = "-", output;
  bool quiet = false, compact = false;
  CLI::App app("pkbarrier analyze [FILE|-]: reads one analysis request (JSON) from FILE, or from standard input\n"
               "when FILE is '-' or absent, runs it and prints the result JSON on stdout. On a terminal it\n"
               "shows the analysis's progress on stderr (percent, elapsed, estimated time left).",
               "pkbarrier analyze");
  app.add_option("FILE", path, "the request file; '-' reads standard input")->type_name("FILE|-")->capture_default_str();
  server::BudgetConfig budget;
  server::AddBudgetFlags(app, &budget, false);
  app.add_option("-o,--output", output,
                 "write the result to FILE instead of stdout (replaced atomically; a level-set result "
                 "is megabytes of JSON)")
      ->type_name("FILE");
  std::string format_name = "json";
  app.add_option("--format", format_name,
                 "json: the result document; or a file of a capture_region result that analysis tools open "
                 "directly, written to -o FILE: netcdf (the value function, NetCDF-4 with CF conventions: "
                 "xarray.open_dataset, ncdump, ParaView), ply (the isosurface, binary PLY) or vtk (the isosurface, "
                 "legacy VTK POLYDATA); api/README.md \"Exports\"")
      ->check(CLI::IsMember({"json", "netcdf", "ply", "vtk"}))
      ->capture_default_str();
  app.add_flag("--compact", compact, "compact JSON (no indentation): about half the bytes of the default 2-space form");
  app.add_flag("-q,--quiet", quiet, "no progress line on stderr (it is shown only when stderr is a terminal)");
  app.footer(kExitCodes);
  try {
    app.parse(std::vector<std::string>(args.rbegin(), args.rend()));  // CLI11 takes them reversed
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    err << "pkbarrier analyze: " << e.what() << "\nusage: pkbarrier analyze [FILE|-] (--help for more)\n";
    return kExitBadInput;
  }
  std::optional<api::ExportFormat> format;
  if (format_name != "json") {
    api::ExportFormat f = api::ExportFormat::kNetcdf;
    api::StringToExportFormat(format_name, &f);
    format = f;
    if (output.empty()) {
      err << "pkbarrier analyze: --format " << format_name << " writes a file: give -o FILE\n"
          << "usage: pkbarrier analyze [FILE|-] (--help for more)\n";
      return kExitBadInput;
    }
  }
  const api::Limits limits;  // 1 MiB, depth 32
  std::string body;
  if (path == "-") {
    body = ReadLimited(in, limits.max_body_bytes);
    if (in.bad()) {
      return BadInput({{"", "cannot read the request from stdin", nullptr}}, out, err);
    }
  } else {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
      const std::string reason = std::strerror(errno);
      return BadInput({{"", "cannot read request file '" + path + "': " + reason, nullptr}}, out, err);
    }
    body = ReadLimited(file, limits.max_body_bytes);
    if (file.bad()) {
      return BadInput({{"", "cannot read request file '" + path + "'", nullptr}}, out, err);
    }
  }
  try {
    auto request = api::AdmitAnalysisRequest(body, limits, budget.ToBudget());
    if (!request) {
      if (request.error().over_budget) return OverBudget(*request.error().over_budget, out, err);
      return BadInput(request.error().violations, out, err);
    }
    if (format) {
      if (auto violations = ExportViolations(*request.value(), *format); !violations.empty()) {
        return BadInput(violations, out, err);
      }
    }
    ProgressLine progress(err, !quiet && &err == &std::cerr && ::isatty(STDERR_FILENO) == 1);
    RunContext run;
    run.on_progress = [&progress](double fraction) { progress.Update(fraction); };
    run.on_diagnostic = [&err, &progress](const std::string& message) {
      progress.Finish();
      err << "pkbarrier: diagnostic: " << message << '\n';
    };
    // The exports also read the value function the run computed.
    api::AnalysisIntermediates produced;
    const api::AnalysisResult result =
        api::RunAnalysisWith(*request.value(), run, {}, format ? &produced : nullptr, budget.ToBudget());
    progress.Finish();
    if (result.over_budget) return OverBudget(*result.over_budget, out, err);
    if (format && result.status == Status::kOk) {
      auto file = api::ExportResult(result.document, request.value()->hash(), produced.value_function, *format);
      if (!file) {
        err << "pkbarrier analyze: no " << format_name << " file: " << file.error().detail << '\n';
        return kExitBadInput;
      }
      if (std::string error; !WriteFileAtomically(output, file.value(), &error)) {
        err << "pkbarrier analyze: cannot write '" << output << "': " << error << '\n';
        return kExitBadInput;
      }
      return kExitOk;
    }
    if (format) {
      // No file: the result (its status and message) on stdout, as for a result that is not ok.
      err << "pkbarrier analyze: nothing written to '" << output << "': the result's status is "
          << StatusToString(result.status) << "\n";
      out << api::DumpJson(result.document, compact ? -1 : 2) << '\n';
      return kExitNotOk;
    }
    const std::string text = api::DumpJson(result.document, compact ? -1 : 2) + '\n';
    if (output.empty()) {
      out << text;
      out.flush();
    } else if (std::string error; !WriteFileAtomically(output, text, &error)) {
      err << "pkbarrier analyze: cannot write '" << output << "': " << error << '\n';
      return kExitBadInput;
    }
    return result.status == Status::kOk ? kExitOk : kExitNotOk;
  } catch (const std::exception& e) {
    // api::InternalError and anything unexpected (e.g. std::bad_alloc) are our fault.
    err << "pkbarrier: internal error: " << e.what() << '\n';
    out << api::InternalProblem(e.what()).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return kExitInternalError;
  }
}

}  // namespace pkbarrier::cli
