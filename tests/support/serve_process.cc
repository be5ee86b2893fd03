#include "support/serve_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;

std::string NewLogPath() {
  static std::atomic<int> counter{0};
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp && *tmp ? tmp : "/tmp") + "/pkb_serve_" + std::to_string(::getpid()) + "_" +
         std::to_string(counter++) + ".log";
}

std::string NewDataDir() {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/pkb_data_XXXXXX";
  return ::mkdtemp(pattern.data()) != nullptr ? pattern : std::string();
}

}  // namespace

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ServeProcess::ServeProcess(std::string binary)
    : binary_(std::move(binary)), stderr_path_(NewLogPath()), data_dir_(NewDataDir()) {}

ServeProcess::~ServeProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  ::unlink(stderr_path_.c_str());
  std::error_code ignored;
  if (!data_dir_.empty()) std::filesystem::remove_all(data_dir_, ignored);
}

bool ServeProcess::Start(const std::vector<std::string>& given) {
  std::vector<std::string> args = given;
  if (!args.empty() && args[0] == "serve" && std::find(args.begin(), args.end(), "--data-dir") == args.end()) {
    args.push_back("--data-dir");
    args.push_back(data_dir_);
  }
  pid_ = ::fork();
  if (pid_ < 0) return false;
  if (pid_ == 0) {
    const int err = ::open(stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_RDWR);
    if (err < 0 || null < 0) ::_exit(127);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(binary_.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary_.c_str(), argv.data());
    ::_exit(127);
  }
  return true;
}

int ServeProcess::WaitForPort(Clock::duration timeout) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    std::istringstream lines(Stderr());
    for (std::string line; std::getline(lines, line);) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (!j.is_discarded() && j.contains("log") && j["log"].value("event", "") == "starting") {
        return j["log"]["config"].value("bound_port", -1);
      }
    }
    if (Exited(std::chrono::milliseconds(0))) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

bool ServeProcess::Exited(Clock::duration timeout) {
  if (pid_ <= 0) return true;
  const auto until = Clock::now() + timeout;
  do {
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
      pid_ = -1;
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } while (Clock::now() < until);
  return false;
}

bool ServeProcess::Signal(int signal) const { return pid_ > 0 && ::kill(pid_, signal) == 0; }

std::string ServeProcess::Stderr() const { return ReadWholeFile(stderr_path_); }

namespace {

// The value of field `name` ("VmRSS:") of /proc/<pid>/status, KiB; −1 when absent.
long StatusKiB(pid_t pid, const std::string& name) {
  if (pid <= 0) return -1;
  std::istringstream status(ReadWholeFile("/proc/" + std::to_string(pid) + "/status"));
  for (std::string line; std::getline(status, line);) {
    if (line.rfind(name, 0) == 0) return std::atol(line.c_str() + name.size());
  }
  return -1;
}

}  // namespace

long ServeProcess::RssKiB() const { return StatusKiB(pid_, "VmRSS:"); }

long ServeProcess::PeakRssKiB() const { return StatusKiB(pid_, "VmHWM:"); }

}  // namespace pkbarrier::testing
