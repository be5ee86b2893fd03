// `pkbarrier serve` as a child process for the tests that need the real executable
// (signals, exit codes, its memory, a port in use): started with arguments, its stderr
// (the JSON log) in a file, the bound port read back from its "starting" line. Killed
// (SIGKILL) if a test leaves it running. A `serve` without --data-dir gets a fresh data
// directory of its own (removed with the object), so that no two tests share a store.
#ifndef PKBARRIER_TESTS_SUPPORT_SERVE_PROCESS_H_
#define PKBARRIER_TESTS_SUPPORT_SERVE_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace pkbarrier::testing {

class ServeProcess {
 public:
  // `binary` is the pkbarrier executable.
  explicit ServeProcess(std::string binary);
  ~ServeProcess();
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  // Runs `binary args...` (stdin and stdout /dev/null, stderr to the log file), with
  // `--data-dir data_dir()` added to a `serve` that names none.
  bool Start(const std::vector<std::string>& args);
  // The bound port from the "starting" log line, or −1 when it does not appear in time
  // (or the process exits first).
  int WaitForPort(std::chrono::steady_clock::duration timeout);
  // True when the process has exited within `timeout`; its wait status in status().
  bool Exited(std::chrono::steady_clock::duration timeout);
  bool Signal(int signal) const;
  pid_t pid() const { return pid_; }
  int status() const { return status_; }
  std::string Stderr() const;
  const std::string& data_dir() const { return data_dir_; }
  // Resident memory (VmRSS), KiB; −1 when it cannot be read.
  long RssKiB() const;
  // Peak resident memory since the start (VmHWM), KiB; −1 when it cannot be read.
  long PeakRssKiB() const;

 private:
  std::string binary_, stderr_path_, data_dir_;
  pid_t pid_ = -1;
  int status_ = 0;
};

std::string ReadWholeFile(const std::string& path);

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_SERVE_PROCESS_H_
