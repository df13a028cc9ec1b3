#pragma once
// timeseries.csv: one row per step, written by rank 0 and flushed row by row so that a crash
// loses nothing already computed.

#include <cstdio>
#include <optional>
#include <string>

#include "tidesph/diagnostics/totals.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::io {

// What the point mass has taken so far (docs/physics.md §7); zeros without one.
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

// A CSV file with its header line; rows are flushed as written. Opened fresh (truncating), or
// to resume a run: keeping the rows whose first column (the step) is below `resume_before`.
class CsvFile {
 public:
  // InputError if it cannot be opened.
  CsvFile(const std::string& path, const char* header,
          std::optional<std::uint64_t> resume_before = {});
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  std::FILE* get() const { return file_; }
  // Flushes the rows written; a failed write (a full disk) is remembered, not thrown, because
  // only rank 0 writes: the run loop asks failed() once a step on every rank together.
  void check();
  bool failed() const { return failed_; }

 private:
  std::FILE* file_ = nullptr;
  bool failed_ = false;
};

class AccretionLog {
 public:
  explicit AccretionLog(const std::string& path) : file_(path, header()) {}
  void write(const AccretionEvent& event);
  bool failed() const { return file_.failed(); }
  static const char* header();

 private:
  CsvFile file_;
};

class TimeseriesWriter {
 public:
  explicit TimeseriesWriter(const std::string& path,
                            std::optional<std::uint64_t> resume_before_step = {})
      : file_(path, header(), resume_before_step) {}
  void write(const TimeseriesRow& row);
  bool failed() const { return file_.failed(); }
  static const char* header();

 private:
  CsvFile file_;
};

// run.log: one line per event of a run, each after its UTC wall time: the start or a restart
// (the version, the code path and the ranks), a change of code path, each checkpoint, a failure
// and the end. A restart appends to it; lines are flushed as written; rank 0 writes it. A line
// that cannot be written is remembered (failed), as for the CSV files.
class RunLog {
 public:
  // InputError if it cannot be opened.
  RunLog(const std::string& path, bool append);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;
  void write(const std::string& event);
  bool failed() const { return failed_; }

 private:
  std::FILE* file_ = nullptr;
  bool failed_ = false;
};

}  // namespace tidesph::io
