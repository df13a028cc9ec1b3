#include "tidesph/io/timeseries.hpp"

#include <cerrno>
#include <cstring>

#include "tidesph/core/errors.hpp"

namespace tidesph::io {

const char* TimeseriesWriter::header() {
  return "step,time,dt,dt_limiter,n_gas,mass_gas,r80,e_kin,e_int,e_grav,e_tot,px,py,pz,n_h_capped,"
         "mass_bh,n_accreted,e_ext,e_absorbed,lz,lz_absorbed";
}

CsvFile::CsvFile(const std::string& path, const char* header) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  std::fprintf(file_, "%s\n", header);
  std::fflush(file_);
}

CsvFile::~CsvFile() {
  if (file_) std::fclose(file_);
}

void TimeseriesWriter::write(const TimeseriesRow& r) {
  const auto& t = r.totals;
  const std::string limiter(timestep::limiter_name(r.step_choice.limiter));
  // %.17g: every double round-trips, so runs can be compared bit for bit.
  std::fprintf(file_.get(),
               "%llu,%.17g,%.17g,%s,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%llu,"
               "%.17g,%llu,%.17g,%.17g,%.17g,%.17g\n",
               static_cast<unsigned long long>(r.step), r.time, r.step_choice.dt, limiter.c_str(),
               static_cast<unsigned long long>(t.n_gas), t.mass_gas, t.r80, t.e_kin, t.e_int,
               t.e_grav, t.e_tot(), t.momentum[0], t.momentum[1], t.momentum[2],
               static_cast<unsigned long long>(r.h_capped), r.accretion.mass_bh,
               static_cast<unsigned long long>(r.accretion.n_accreted), t.e_ext,
               r.accretion.e_absorbed, t.lz, r.accretion.lz_absorbed);
  std::fflush(file_.get());
}

const char* AccretionLog::header() { return "time,id,mass,energy,lz,x,y,z"; }

void AccretionLog::write(const AccretionEvent& e) {
  std::fprintf(file_.get(), "%.17g,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", e.time,
               static_cast<unsigned long long>(e.id), e.mass, e.energy, e.lz, e.position[0],
               e.position[1], e.position[2]);
  std::fflush(file_.get());
}

}  // namespace tidesph::io
