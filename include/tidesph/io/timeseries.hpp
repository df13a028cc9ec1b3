#pragma once
// timeseries.csv: one row per step, written by rank 0 and flushed row by row so that a crash
// loses nothing already computed.

#include <cstdio>
#include <string>

#include "tidesph/diagnostics/totals.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::io {

struct TimeseriesRow {
  std::uint64_t step = 0;
  double time = 0.0;
  timestep::StepChoice step_choice;  // the step that led to this state
  diagnostics::Totals totals;
  std::uint64_t h_capped = 0;
};

class TimeseriesWriter {
 public:
  // Opens (truncating) the file and writes the header.
  explicit TimeseriesWriter(const std::string& path);
  ~TimeseriesWriter();
  TimeseriesWriter(const TimeseriesWriter&) = delete;
  TimeseriesWriter& operator=(const TimeseriesWriter&) = delete;

  void write(const TimeseriesRow& row);

  static const char* header();

 private:
  std::FILE* file_ = nullptr;
};

}  // namespace tidesph::io
