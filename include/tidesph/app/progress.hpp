#pragma once
// Rank 0's progress report on long runs: a live line on a terminal, plain lines otherwise.

#include <chrono>
#include <cstdint>
#include <string>

namespace tidesph::app {

class Progress {
 public:
  Progress(double end_time, double line_interval_seconds, bool enabled);
  void update(std::uint64_t step, double time, double dt, const std::string& limiter);
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  double end_time_;
  double line_interval_;
  bool enabled_;
  bool terminal_;
  Clock::time_point start_;
  Clock::time_point last_;
  bool printed_live_ = false;
};

// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace tidesph::app
