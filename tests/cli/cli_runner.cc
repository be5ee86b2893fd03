#include "cli_runner.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace pkbarrier::testing {
namespace {

std::string TempPath(const std::string& suffix) {
  static std::atomic<int> counter{0};
  return ::testing::TempDir() + "pkb_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + suffix;
}

}  // namespace

nlohmann::json CliRun::Json() const {
  try {
    return nlohmann::json::parse(out);
  } catch (const nlohmann::json::exception& e) {
    ADD_FAILURE() << "stdout is not JSON: " << e.what() << "\n" << out.substr(0, 500);
    return nullptr;
  }
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string DataFile(const std::string& name) { return std::string(PKB_TEST_DATA_DIR) + "/" + name; }

std::string WriteTempFile(const std::string& content) {
  const std::string path = TempPath(".json");
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

CliRun RunCli(const std::string& arguments, const std::optional<std::string>& stdin_file) {
  const std::string out_path = TempPath(".out"), err_path = TempPath(".err");
  const std::string command = Quote(PKB_CLI_PATH) + " " + arguments + " < " +
                              (stdin_file ? Quote(*stdin_file) : std::string("/dev/null")) + " > " +
                              Quote(out_path) + " 2> " + Quote(err_path);
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = ReadFile(out_path);
  run.err = ReadFile(err_path);
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  return run;
}

}  // namespace pkbarrier::testing
