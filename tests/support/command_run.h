// Runs a shell command with a string as its standard input and collects what it prints
// (stdout and stderr together) and its exit code: for the tests that check an output with an
// outside tool (promtool, Python's csv module). The input goes through a temporary file named
// after the process id and `tag`, removed after the run. Not thread-safe for one tag.
#ifndef PKBARRIER_TESTS_SUPPORT_COMMAND_RUN_H_
#define PKBARRIER_TESTS_SUPPORT_COMMAND_RUN_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace pkbarrier::testing {

struct CommandRun {
  int exit_code = -1;  // -1 when the command could not be started or did not exit
  std::string output;  // stdout and stderr
};

inline CommandRun RunWithStdin(const std::string& command, const std::string& input, const std::string& tag) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("pkb_" + tag + "_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(file, std::ios::binary) << input;
  CommandRun run;
  FILE* pipe = ::popen((command + " < '" + file.string() + "' 2>&1").c_str(), "r");
  if (pipe != nullptr) {
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) run.output.append(buffer, n);
    const int status = ::pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::filesystem::remove(file);
  return run;
}

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_COMMAND_RUN_H_
