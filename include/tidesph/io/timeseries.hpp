#pragma once
// timeseries.csv: one row per step, written by rank 0 and flushed row by row so that a crash
// loses nothing already computed.

#include <cstdio>
#include <string>

#include "tidesph/diagnostics/totals.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::io {

// What the point mass has taken so far (SPEC 7); zeros without one.
struct AccretionTotals {
  double mass_bh = 0.0;
  std::uint64_t n_accreted = 0;
  double e_absorbed = 0.0;   // the whole change of e_tot caused by absorptions, summed
  double lz_absorbed = 0.0;  // likewise for lz
};

struct TimeseriesRow {
  std::uint64_t step = 0;
  double time = 0.0;
  timestep::StepChoice step_choice;  // the step that led to this state
  diagnostics::Totals totals;
  std::uint64_t h_capped = 0;
  AccretionTotals accretion;
};

// accretion.csv: one row per absorbed particle, what it took into the point mass.
struct AccretionEvent {
  ParticleId id;
  double time;
  double mass;
  double energy;  // its m v^2/2 + m u + m phi_self + m psi at absorption
  double lz;
  double position[3];
  int rank;  // the rank that owned it
};

class AccretionLog {
 public:
  explicit AccretionLog(const std::string& path);
  ~AccretionLog();
  AccretionLog(const AccretionLog&) = delete;
  AccretionLog& operator=(const AccretionLog&) = delete;
  void write(const AccretionEvent& event);

 private:
  std::FILE* file_ = nullptr;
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
