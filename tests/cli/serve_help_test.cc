// `pkbarrier serve --help` lists every setting of ServerConfig as a flag with its unit,
// default and environment variable; bad values exit 2 naming the flag or the variable.
#include <cctype>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "config.h"

namespace pkbarrier::testing {
namespace {

struct Expected {
  std::string unit;           // the value's name in the help, e.g. SECONDS
  std::string default_value;  // as the help prints it after '='
};

// One entry per setting; a setting added to ServerConfig without one fails the test.
const std::map<std::string, Expected> kFlags = {
    {"host", {"ADDRESS", "127.0.0.1"}},     {"port", {"PORT", "8080"}},
    {"workers", {"THREADS", "0"}},          {"http_threads", {"THREADS", "64"}},
    {"queue_capacity", {"OPERATIONS", "1024"}}, {"max_body_bytes", {"BYTES", "1048576"}},
    {"operation_ttl_s", {"SECONDS", "3600"}}, {"deadline_s", {"SECONDS", "300"}},
    {"cache_bytes", {"BYTES", "268435456"}}, {"grace_s", {"SECONDS", "20"}},
    {"data_dir", {"DIR", "pkbarrier-data"}}, {"data_max_mb", {"MB", "4096"}},
    {"keep_alive_s", {"SECONDS", "30"}},    {"log_level", {"LEVEL", "info"}},
    {"tokens_file", {"PATH", ""}},          {"insecure", {"", ""}},  // a switch: no value, no default
    {"max_connections", {"CONNECTIONS", "1024"}}, {"request_timeout_s", {"SECONDS", "10"}},
    {"max_header_bytes", {"BYTES", "65536"}}, {"max_header_fields", {"FIELDS", "100"}},
    {"max_result_mb", {"MB", "64"}},        {"max_memory_mb", {"MB", "2000"}},
    {"max_work_s", {"CPU-SECONDS", "3600"}}, {"max_batch_result_mb", {"MB", "256"}},
    {"max_batch_work_s", {"CPU-SECONDS", "36000"}},
    {"store", {"URL", ""}},                 {"lease_s", {"SECONDS", "15"}},
};

std::string Flag(std::string key) {
  for (char& c : key) c = c == '_' ? '-' : c;
  return "--" + key;
}

std::string Env(std::string key) {
  for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return "PKB_" + key;
}

TEST(ServeHelp, ListsEveryFlagWithUnitDefaultAndEnvironmentVariable) {
  const CliRun help = RunCli("serve --help");
  ASSERT_EQ(help.exit_code, 0) << help.err;
  // Every setting the service reports at start (ToJson) is a flag.
  const nlohmann::json settings = server::ServerConfig{}.ToJson();
  ASSERT_EQ(settings.size(), kFlags.size());
  for (const auto& [key, value] : settings.items()) {
    const auto expected = kFlags.find(key);
    ASSERT_NE(expected, kFlags.end()) << "a new setting '" << key << "': give it an entry in kFlags";
    const std::string flag = Flag(key);
    const std::size_t at = help.out.find("\n  " + flag + " ");
    ASSERT_NE(at, std::string::npos) << flag << " is not listed:\n" << help.out;
    std::string line = help.out.substr(at + 1, help.out.find('\n', at + 1) - at - 1);
    // The line: "--flag UNIT[:TYPE range]=DEFAULT (Env:PKB_...)", the description below it.
    EXPECT_EQ(line.find("  " + flag + " " + expected->second.unit), 0u) << line;
    if (expected->second.default_value.empty()) {
      EXPECT_EQ(line.substr(0, line.find("(Env:")).find('='), std::string::npos) << line;
    } else {
      EXPECT_NE(line.find("=" + expected->second.default_value + " "), std::string::npos) << line;
    }
    EXPECT_NE(line.find("(Env:" + Env(key) + ")"), std::string::npos) << line;
    // The description follows on the line, or (a long flag) on the next one.
    std::string description = line.substr(line.find(')', line.find("(Env:")) + 1);
    if (description.find_first_not_of(' ') == std::string::npos) {
      const std::size_t next = help.out.find('\n', at + 1) + 1;
      description = help.out.substr(next, help.out.find('\n', next) - next);
      EXPECT_EQ(description.find("  --"), std::string::npos) << flag << " has no description";
    }
    EXPECT_NE(description.find_first_not_of(' '), std::string::npos) << flag << " has no description";
  }
}

TEST(ServeHelp, BadValuesExitWithTheBadInputCodeNamingTheFlagOrVariable) {
  for (const char* args : {"--port 70000", "--port=x", "--workers -1", "--log-level loud", "--grace-s 1e9", "--bogus 1",
                           "--port", "--max-result-mb 0", "--max-work-s -1", "--max-memory-mb x"}) {
    const CliRun run = RunCli(std::string("serve ") + args);
    EXPECT_EQ(run.exit_code, 2) << args;
    EXPECT_NE(run.err.find("pkbarrier serve: "), std::string::npos) << args << ": " << run.err;
    const std::string flag = std::string(args).substr(0, std::string(args).find_first_of(" ="));
    EXPECT_NE(run.err.find(flag), std::string::npos) << args << ": " << run.err;
  }
  ASSERT_EQ(::setenv("PKB_DEADLINE_S", "0", 1), 0);
  const CliRun env = RunCli("serve");
  ::unsetenv("PKB_DEADLINE_S");
  EXPECT_EQ(env.exit_code, 2);
  EXPECT_NE(env.err.find("PKB_DEADLINE_S='0'"), std::string::npos) << env.err;
}

}  // namespace
}  // namespace pkbarrier::testing
