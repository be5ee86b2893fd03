// `redis-server` as a child process for the tests of the distributed store (issue 13): on
// a free loopback port, with its AOF (appendfsync always) in a directory of its own, so a
// test can stop it and start it again on the same port with everything it had. Killed
// (SIGKILL) if a test leaves it running. Available() says whether redis-server is
// installed (tools/install_deps.sh installs it; a test without it skips, saying so).
#ifndef PKBARRIER_TESTS_SUPPORT_REDIS_PROCESS_H_
#define PKBARRIER_TESTS_SUPPORT_REDIS_PROCESS_H_

#include <sys/types.h>

#include <string>
#include <vector>

namespace pkbarrier::testing {

class RedisProcess {
 public:
  // `extra`: more redis-server arguments (e.g. {"--requirepass", "secret"}).
  explicit RedisProcess(std::vector<std::string> extra = {});
  ~RedisProcess();
  RedisProcess(const RedisProcess&) = delete;
  RedisProcess& operator=(const RedisProcess&) = delete;

  static bool Available();
  // Starts it (on the same port and directory as before, after a Stop) and waits until it
  // answers PING; false when it does not within 10 s.
  bool Start();
  // SIGTERM (Redis writes its AOF and exits) and waits for the exit.
  void Stop();
  int port() const { return port_; }
  std::string Url() const { return "redis://127.0.0.1:" + std::to_string(port_); }
  std::string Log() const;

 private:
  std::vector<std::string> extra_;
  std::string dir_;
  int port_ = 0;
  pid_t pid_ = -1;
};

// In a GoogleTest body: skips the test, saying why, where redis-server is not installed.
#define PKB_SKIP_WITHOUT_REDIS()                                                                       \
  if (!::pkbarrier::testing::RedisProcess::Available()) {                                              \
    GTEST_SKIP() << "redis-server is not installed (/usr/bin/redis-server; tools/install_deps.sh "     \
                    "installs it): the distributed store's tests need a real Redis";                   \
  }

// A TCP port nobody listens on now (bound to port 0 and released).
int FreeLoopbackPort();

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_REDIS_PROCESS_H_
