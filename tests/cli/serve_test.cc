// `pkbarrier serve` as a process: started on port 0 (the bound port read back from its
// "starting" log line), it answers /readyz, accepts a slow analysis, and on SIGTERM with
// that operation in flight drains and exits 0 within the grace period, logging the signal
// and its stop. Plain sockets: no HTTP client library.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;


struct HttpAnswer {
  int status = -1;  // −1: no answer
  std::string head, body;
};

// One request on a fresh connection (Connection: close), read to EOF; 5 s timeouts.
HttpAnswer Http(int port, const std::string& method, const std::string& target, const std::string& body = "") {
  HttpAnswer answer;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return answer;
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return answer;
  }
  std::string request = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  if (!body.empty() || method == "POST") {
    request += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  request += "\r\n" + body;
  for (std::size_t sent = 0; sent < request.size();) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      ::close(fd);
      return answer;
    }
    sent += static_cast<std::size_t>(n);
  }
  std::string raw;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    raw.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const std::size_t split = raw.find("\r\n\r\n");
  if (raw.rfind("HTTP/1.1 ", 0) != 0 || split == std::string::npos) return answer;
  answer.status = std::atoi(raw.c_str() + 9);
  answer.head = raw.substr(0, split);
  answer.body = raw.substr(split + 4);
  return answer;
}

// The server process, its stderr in a file; killed (SIGKILL) if the test leaves it running.
class ServeProcess {
 public:
  explicit ServeProcess(const std::string& stderr_path) : stderr_path_(stderr_path) {}
  ~ServeProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool Start(const std::vector<std::string>& args) {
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
      argv.push_back(const_cast<char*>(PKB_CLI_PATH));
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(PKB_CLI_PATH, argv.data());
      ::_exit(127);
    }
    return true;
  }
  // The bound port from the "starting" log line, or −1 when it does not appear in time.
  int WaitForPort(Clock::duration timeout) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      std::istringstream lines(ReadFile(stderr_path_));
      for (std::string line; std::getline(lines, line);) {
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded() && j.contains("log") && j["log"].value("event", "") == "starting") {
          return j["log"]["config"].value("bound_port", -1);
        }
      }
      if (Exited(0ms)) return -1;
      std::this_thread::sleep_for(20ms);
    }
    return -1;
  }
  // True when the process has exited within `timeout`; its wait status in status().
  bool Exited(Clock::duration timeout) {
    if (pid_ <= 0) return true;
    const auto until = Clock::now() + timeout;
    do {
      if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
        pid_ = -1;
        return true;
      }
      std::this_thread::sleep_for(10ms);
    } while (Clock::now() < until);
    return false;
  }
  pid_t pid() const { return pid_; }
  int status() const { return status_; }
  std::string Stderr() const { return ReadFile(stderr_path_); }

 private:
  std::string stderr_path_;
  pid_t pid_ = -1;
  int status_ = 0;
};

// Starts `pkbarrier serve --grace-s grace_s`, submits `request` (202), waits until it runs,
// sends SIGTERM and expects exit status 0 within the grace period + 3 s, with the signal
// and the stop logged.
void SigtermWithOperationInFlight(const std::string& request, double grace_s) {
  ServeProcess server(WriteTempFile(""));
  std::ostringstream grace;
  grace << grace_s;
  ASSERT_TRUE(server.Start({"serve", "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--grace-s", grace.str()}));
  const int port = server.WaitForPort(5s);
  ASSERT_GT(port, 0) << server.Stderr();

  HttpAnswer ready;
  for (const auto until = Clock::now() + 5s; Clock::now() < until; std::this_thread::sleep_for(20ms)) {
    ready = Http(port, "GET", "/readyz");
    if (ready.status == 200) break;
  }
  ASSERT_EQ(ready.status, 200) << ready.head << ready.body;

  const HttpAnswer accepted = Http(port, "POST", "/v1/analyses", request);
  ASSERT_EQ(accepted.status, 202) << accepted.head << accepted.body;
  const auto op = nlohmann::json::parse(accepted.body, nullptr, false);
  ASSERT_FALSE(op.is_discarded()) << accepted.body;
  const std::string name = op.value("name", "");
  ASSERT_EQ(name.rfind("operations/", 0), 0u) << accepted.body;

  // Until the worker has picked it up (and it is not done yet): in flight.
  std::string state;
  for (const auto until = Clock::now() + 5s; Clock::now() < until && state != "running";
       std::this_thread::sleep_for(5ms)) {
    const HttpAnswer poll = Http(port, "GET", "/v1/" + name);
    const auto j = nlohmann::json::parse(poll.body, nullptr, false);
    if (!j.is_discarded() && j.contains("metadata")) state = j["metadata"].value("state", "");
    ASSERT_NE(state, "succeeded") << "the analysis finished before SIGTERM; make it slower";
  }
  ASSERT_EQ(state, "running") << server.Stderr();

  const double limit_s = grace_s + 3.0;
  const auto signalled = Clock::now();
  ASSERT_EQ(::kill(server.pid(), SIGTERM), 0);
  ASSERT_TRUE(server.Exited(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit_s))))
      << "still running " << limit_s << " s after SIGTERM\n"
      << server.Stderr();
  const double took_s = std::chrono::duration<double>(Clock::now() - signalled).count();
  ASSERT_TRUE(WIFEXITED(server.status())) << "killed by a signal\n" << server.Stderr();
  EXPECT_EQ(WEXITSTATUS(server.status()), 0) << server.Stderr();
  EXPECT_LE(took_s, limit_s);
  const std::string log = server.Stderr();
  EXPECT_NE(log.find(R"("event":"signal")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("signal":"SIGTERM")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("event":"stopped")"), std::string::npos) << log;
}

// A partition over a 2000-ν band (≈ 0.3 s here): it finishes within the 2 s grace period.
TEST(Serve, SigtermLetsARunningOperationFinishAndExitsZero) {
  SigtermWithOperationInFlight(
      R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},)"
      R"("band":{"nu":{"min":-3,"max":0.4,"count":2000}}})",
      2.0);
}

// The same at the finest sampling (≈ 1.5 s here) with a 0.3 s grace period: the operation
// is cancelled when the grace period ends, and the process still exits 0.
TEST(Serve, SigtermCancelsAnOperationPastTheGracePeriodAndExitsZero) {
  SigtermWithOperationInFlight(
      R"({"kind":"partition","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},)"
      R"("search":{"nu_samples":2000,"dwell_samples":2000},)"
      R"("band":{"nu":{"min":-3,"max":0.4,"count":2000},"singular_family_samples":2000,"bins":1000}})",
      0.3);
}

}  // namespace
}  // namespace pkbarrier::testing
