// pkbarrier: the command-line entry point, a subcommand dispatcher.
//   pkbarrier analyze [FILE|-]   run one analysis request (JSON) and print the result
//   pkbarrier --version          print the code and schema versions
//   pkbarrier help               print usage
//   pkbarrier serve [flags]      run the HTTP service (serve_command.h)
#include <iostream>
#include <string>
#include <vector>

#include "analyze_command.h"
#include "exit_codes.h"
#include "pkbarrier/api/version.h"
#include "serve_command.h"

namespace {

constexpr const char kUsage[] =
    "usage: pkbarrier <command> [arguments]\n"
    "\n"
    "commands:\n"
    "  analyze [FILE|-]  read an analysis request (JSON) from FILE, or stdin when FILE is '-'\n"
    "                    or absent, run it and print the result JSON on stdout\n"
    "  serve [flags]     run the HTTP service (default 127.0.0.1:8080); flags and PKB_*\n"
    "                    environment variables: --host --port --workers --http-threads\n"
    "                    --queue-capacity --max-body-bytes --operation-ttl-s --deadline-s\n"
    "                    --cache-bytes --grace-s --keep-alive-s --log-level\n"
    "  help              print this help\n"
    "  --version         print the version\n"
    "\n"
    "exit codes of analyze:\n"
    "  0  the analysis ran and its status is \"ok\"\n"
    "  1  the analysis ran but its status is not \"ok\" (the result, with status and message,\n"
    "     is still printed)\n"
    "  2  bad input: unreadable file, malformed JSON or an invalid request (one line per\n"
    "     violation on stderr, an RFC 9457 problem document on stdout), or bad usage\n"
    "  3  internal error (a bug in pkbarrier)\n";

}  // namespace

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kUsage;
    return pkbarrier::cli::kExitBadInput;
  }
  const std::string& command = args[0];
  if (command == "analyze" && args.size() == 2 && (args[1] == "--help" || args[1] == "-h")) {
    std::cout << kUsage;  // not a request file named --help
    return pkbarrier::cli::kExitOk;
  }
  if (command == "analyze") {
    return pkbarrier::cli::RunAnalyzeCommand({args.begin() + 1, args.end()}, std::cin, std::cout, std::cerr);
  }
  if (command == "serve") {
    return pkbarrier::server::RunServeCommand({args.begin() + 1, args.end()});
  }
  if (command == "--version" || command == "version") {
    std::cout << "pkbarrier " << pkbarrier::api::kCodeVersion << " (schema " << pkbarrier::api::kSchemaVersion
              << ")\n";
    return pkbarrier::cli::kExitOk;
  }
  if (command == "help" || command == "--help" || command == "-h") {
    std::cout << kUsage;
    return pkbarrier::cli::kExitOk;
  }
  std::cerr << "pkbarrier: unknown command '" << command << "'\n" << kUsage;
  return pkbarrier::cli::kExitBadInput;
}
