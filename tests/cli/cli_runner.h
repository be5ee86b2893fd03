// Runs the pkbarrier executable (PKB_CLI_PATH) as a subprocess through /bin/sh,
// capturing its exit code, stdout and stderr in temporary files.
#ifndef PKBARRIER_TESTS_CLI_CLI_RUNNER_H_
#define PKBARRIER_TESTS_CLI_CLI_RUNNER_H_

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace pkbarrier::testing {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
  // stdout parsed as JSON (fails the test if it is not).
  nlohmann::json Json() const;
};

// `arguments` are appended verbatim after the executable (quote them yourself); when
// `stdin_file` is given it is redirected to standard input, else stdin is /dev/null.
CliRun RunCli(const std::string& arguments, const std::optional<std::string>& stdin_file = std::nullopt);

std::string DataFile(const std::string& name);  // tests/data/<name>
std::string ReadFile(const std::string& path);
// A fresh file under the test temp directory holding `content`; returns its path.
std::string WriteTempFile(const std::string& content);
std::string Quote(const std::string& s);  // single-quoted for /bin/sh

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_CLI_CLI_RUNNER_H_
