// pkbarrier: the command-line entry point, a subcommand dispatcher.
//   pkbarrier analyze [FILE|-]   run one analysis request (JSON) and print the result
//                                (analyze_command.h; --help)
//   pkbarrier --version          print the code and schema versions
//   pkbarrier help               print usage
//   pkbarrier serve [flags]      run the HTTP service (serve_command.h; --help lists the flags)
//   pkbarrier worker [flags]     run numerical workers on a Redis store (serve_command.h)
#include <iostream>
#include <string>
#include <vector>

#include "analyze_command.h"
#include "exit_codes.h"
#include "pkbarrier/api/version.h"
#include "serve_command.h"

namespace {

const std::string kUsage = std::string(
    "usage: pkbarrier <command> [arguments]\n"
    "\n"
    "commands:\n"
    "  analyze [FILE|-]  read an analysis request (JSON) from FILE, or stdin when FILE is '-'\n"
    "                    or absent, run it and print the result JSON on stdout; with --format\n"
    "                    netcdf|ply|vtk -o FILE, write a capture_region's value function or\n"
    "                    isosurface as a file instead (`pkbarrier analyze --help`)\n"
    "  serve [flags]     run the HTTP service (default 127.0.0.1:8080); `pkbarrier serve --help`\n"
    "                    lists its flags with their units, defaults and PKB_* environment variables\n"
    "  worker --store redis://HOST:PORT [flags]\n"
    "                    run numerical workers that take their jobs from Redis (the distributed\n"
    "                    store), with /livez, /readyz and /metrics on --port (default 8081)\n"
    "  help              print this help\n"
    "  --version         print the version\n"
    "\n") + pkbarrier::cli::kExitCodes + "\n" + pkbarrier::cli::kServeExitCodes;

}  // namespace

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kUsage;
    return pkbarrier::cli::kExitBadInput;
  }
  const std::string& command = args[0];
  if (command == "analyze") {
    return pkbarrier::cli::RunAnalyzeCommand({args.begin() + 1, args.end()}, std::cin, std::cout, std::cerr);
  }
  if (command == "serve") {
    return pkbarrier::server::RunServeCommand({args.begin() + 1, args.end()});
  }
  if (command == "worker") {
    return pkbarrier::server::RunWorkerCommand({args.begin() + 1, args.end()});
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
