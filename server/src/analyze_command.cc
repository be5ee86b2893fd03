#include "analyze_command.h"

#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>

#include <CLI/CLI.hpp>

#include "config.h"
#include "exit_codes.h"
#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/json_document.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/run_context.h"
#include "problems.h"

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
  std::string path = "-";
  CLI::App app("pkbarrier analyze [FILE|-]: reads one analysis request (JSON) from FILE, or from standard input\n"
               "when FILE is '-' or absent, runs it and prints the result JSON on stdout.",
               "pkbarrier analyze");
  app.add_option("FILE", path, "the request file; '-' reads standard input")->type_name("FILE|-")->capture_default_str();
  server::BudgetConfig budget;
  server::AddBudgetFlags(app, &budget, false);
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
    RunContext run;
    run.on_diagnostic = [&err](const std::string& message) { err << "pkbarrier: diagnostic: " << message << '\n'; };
    const api::AnalysisResult result = api::RunAnalysis(*request.value(), run, budget.ToBudget());
    if (result.over_budget) return OverBudget(*result.over_budget, out, err);
    out << api::DumpJson(result.document) << '\n';
    out.flush();
    return result.status == Status::kOk ? kExitOk : kExitNotOk;
  } catch (const std::exception& e) {
    // api::InternalError and anything unexpected (e.g. std::bad_alloc) are our fault.
    err << "pkbarrier: internal error: " << e.what() << '\n';
    out << api::InternalProblem(e.what()).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return kExitInternalError;
  }
}

}  // namespace pkbarrier::cli
