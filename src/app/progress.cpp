#include "tidesph/app/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace tidesph::app {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", s);
  return buf;
}

Progress::Progress(double end_time, double line_interval_seconds, bool enabled)
    : end_time_(end_time),
      line_interval_(line_interval_seconds),
      enabled_(enabled),
      terminal_(isatty(STDERR_FILENO) != 0),
      start_(Clock::now()),
      last_(start_) {}

void Progress::update(std::uint64_t step, double time, double dt, const std::string& limiter) {
  if (!enabled_) return;
  const auto now = Clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  const double interval = terminal_ ? 0.25 : line_interval_;
  if (since_last < interval) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = time / end_time_;
  // Time left from the average rate so far: simulated time per wall second.
  const double left = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : NAN;
  std::fprintf(
      stderr, "%st = %.4g / %.4g (%5.1f%%)  step %llu  dt %.3e [%s]  elapsed %s  left ~%s%s",
      terminal_ ? "\r\033[K" : "", time, end_time_, 100.0 * fraction,
      static_cast<unsigned long long>(step), dt, limiter.c_str(), format_duration(elapsed).c_str(),
      format_duration(left).c_str(), terminal_ ? "" : "\n");
  std::fflush(stderr);
  printed_live_ = terminal_;
}

void Progress::finish() {
  if (enabled_ && printed_live_) std::fprintf(stderr, "\n");
}

}  // namespace tidesph::app
