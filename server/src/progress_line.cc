// The progress line (progress_line.h).
#include "progress_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

namespace pkbarrier::cli {

ProgressLine::ProgressLine(std::ostream& err, bool enabled, std::chrono::milliseconds interval,
                           std::function<Clock::time_point()> now)
    : err_(err), enabled_(enabled), interval_(interval), now_(std::move(now)), start_(now_()) {}

std::string ProgressLine::Text(double fraction, double elapsed_s) {
  const double f = std::clamp(fraction, 0.0, 1.0);
  char text[96];
  if (f >= 0.01 && elapsed_s >= 1.0 && f < 1.0) {
    const double left = elapsed_s * (1.0 - f) / f;
    std::snprintf(text, sizeof text, "[%3d%%] %6.1f s elapsed, about %.0f s left", static_cast<int>(std::floor(100 * f)),
                  elapsed_s, std::ceil(left));
  } else {
    std::snprintf(text, sizeof text, "[%3d%%] %6.1f s elapsed", static_cast<int>(std::floor(100 * f)), elapsed_s);
  }
  return text;
}

void ProgressLine::Update(double fraction) {
  if (!enabled_) return;
  const Clock::time_point t = now_();
  if (width_ > 0 && t - last_ < interval_) return;
  last_ = t;
  const std::string text = Text(fraction, std::chrono::duration<double>(t - start_).count());
  err_ << '\r' << text << std::string(width_ > text.size() ? width_ - text.size() : 0, ' ') << std::flush;
  width_ = text.size();
}

void ProgressLine::Finish() {
  if (!enabled_ || width_ == 0) return;
  err_ << '\r' << std::string(width_, ' ') << '\r' << std::flush;
  width_ = 0;
}

}  // namespace pkbarrier::cli
