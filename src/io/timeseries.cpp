#include "tidesph/io/timeseries.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <vector>

#include "tidesph/core/errors.hpp"

namespace tidesph::io {

const char* TimeseriesWriter::header() {
  return "step,time,dt,dt_limiter,n_gas,mass_gas,r80,e_kin,e_int,e_grav,e_tot,px,py,pz,n_h_capped,"
         "mass_bh,n_accreted,e_ext,e_absorbed,lz,lz_absorbed";
}

CsvFile::CsvFile(const std::string& path, const char* header,
                 std::optional<std::uint64_t> resume_before) {
  std::vector<std::string> kept;
  if (resume_before) {
    // The rows a restarted run will write again (from its checkpoint's step on) are dropped.
    std::ifstream in(path);
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
      if (first) {
        first = false;
        if (line != header) break;  // another layout: start afresh
        continue;
      }
      char* end = nullptr;
      const unsigned long long step = std::strtoull(line.c_str(), &end, 10);
      if (end == line.c_str() || *end != ',' || step >= *resume_before) break;
      kept.push_back(line);
    }
  }
  const std::string temporary = path + ".tmp";
  std::FILE* out = std::fopen(temporary.c_str(), "w");
  if (!out) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  std::fprintf(out, "%s\n", header);
  for (const auto& line : kept) std::fprintf(out, "%s\n", line.c_str());
  const bool written = std::fflush(out) == 0 && std::fclose(out) == 0;
  if (!written || std::rename(temporary.c_str(), path.c_str()) != 0)
    throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
}

void CsvFile::check() {
  if (std::fflush(file_) != 0 || std::ferror(file_)) failed_ = true;
}

CsvFile::~CsvFile() {
  if (file_) std::fclose(file_);
}

void TimeseriesWriter::write(const TimeseriesRow& r) {
  const auto& t = r.totals;
  const std::string limiter(timestep::limiter_name(r.step_choice.limiter));
  // %.17g: every double round-trips, so runs can be compared bit for bit.
  std::fprintf(
      file_.get(),
      "%llu,%.17g,%.17g,%s,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%llu,"
      "%.17g,%llu,%.17g,%.17g,%.17g,%.17g\n",
      static_cast<unsigned long long>(r.step), r.time, r.step_choice.dt, limiter.c_str(),
      static_cast<unsigned long long>(t.n_gas), t.mass_gas, t.r80, t.e_kin, t.e_int, t.e_grav,
      t.e_tot(), t.momentum[0], t.momentum[1], t.momentum[2],
      static_cast<unsigned long long>(r.h_capped), r.accretion.mass_bh,
      static_cast<unsigned long long>(r.accretion.n_accreted), t.e_ext, r.accretion.e_absorbed,
      t.lz, r.accretion.lz_absorbed);
  file_.check();
}

const char* AccretionLog::header() { return "time,id,mass,energy,lz,x,y,z"; }

void AccretionLog::write(const AccretionEvent& e) {
  std::fprintf(file_.get(), "%.17g,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", e.time,
               static_cast<unsigned long long>(e.id), e.mass, e.energy, e.lz, e.position[0],
               e.position[1], e.position[2]);
  file_.check();
}

RunLog::RunLog(const std::string& path, bool append) {
  file_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!file_) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
}

RunLog::~RunLog() {
  if (file_) std::fclose(file_);
}

void RunLog::write(const std::string& event) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  if (std::fprintf(file_, "%s %s\n", stamp, one_line(event).c_str()) < 0 || std::fflush(file_) != 0)
    failed_ = true;
}

}  // namespace tidesph::io
