// The progress line of `pkbarrier analyze` on a terminal: "[ 42%]  12.3 s elapsed, about
// 17 s left", rewritten in place (carriage return) at most every `interval`, and erased when
// the analysis ends. Silent unless enabled (the CLI enables it when stderr is a terminal and
// --quiet is not given), so pipes and logs get nothing extra.
//
// Not thread-safe: Update runs on the computing thread (RunContext::on_progress), Finish
// after it returns.
#ifndef PKBARRIER_SERVER_PROGRESS_LINE_H_
#define PKBARRIER_SERVER_PROGRESS_LINE_H_

#include <chrono>
#include <functional>
#include <iosfwd>
#include <string>

namespace pkbarrier::cli {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  // `now` is injectable for tests.
  ProgressLine(std::ostream& err, bool enabled, std::chrono::milliseconds interval = std::chrono::milliseconds(200),
               std::function<Clock::time_point()> now = Clock::now);

  // Progress `fraction` in [0, 1] of the whole analysis.
  void Update(double fraction);
  // Erases the line (when one was written).
  void Finish();

  // The text for `fraction` after `elapsed_s` seconds (no estimate below 1 % or before 1 s).
  static std::string Text(double fraction, double elapsed_s);

 private:
  std::ostream& err_;
  const bool enabled_;
  const std::chrono::milliseconds interval_;
  const std::function<Clock::time_point()> now_;
  const Clock::time_point start_;
  Clock::time_point last_{};
  std::size_t width_ = 0;  // of the last line written, to erase it
};

}  // namespace pkbarrier::cli

#endif  // PKBARRIER_SERVER_PROGRESS_LINE_H_
