#include "tidesph/diagnostics/energy_guard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tidesph::diagnostics {

std::optional<std::string> EnergyGuard::observe(double time, double energy, double scale) {
  EnergyGuardMemory& m = memory_;
  if (factor_ > 0.0 && !(std::isfinite(energy) && std::isfinite(scale))) {
    std::ostringstream msg;
    msg << "total energy e_tot + e_absorbed is " << energy << " (energy scale " << scale
        << ") at t = " << time;
    return msg.str();
  }
  const double previous_scale = m.previous_scale;
  m.previous_scale = scale;
  // A low state with no energy scale (nothing moves, pulls or presses) cannot judge a rise: the
  // next state takes its place.
  if (!m.seen || energy < m.low_energy || !(m.low_scale > 0.0)) {
    m.seen = true;
    m.low_energy = energy;
    m.low_scale = scale;
    m.low_time = time;
    return std::nullopt;
  }
  const double reference = std::max(m.low_scale, previous_scale);
  const double ratio = (energy - m.low_energy) / reference;
  m.largest_ratio = std::max(m.largest_ratio, ratio);
  if (factor_ <= 0.0 || ratio <= factor_) return std::nullopt;
  std::ostringstream msg;
  msg.precision(6);
  msg << "total energy e_tot + e_absorbed rose to " << energy << " at t = " << time << ", " << ratio
      << " times the energy scale " << reference
      << " (e_kin + |e_int| + |e_grav| + |e_ext|) above its lowest value " << m.low_energy
      << " (t = " << m.low_time << "), over time.energy_guard = " << factor_
      << ": steps too long for the forces (a runaway, or an energy error as large as the"
      << " energies in play)";
  return msg.str();
}

}  // namespace tidesph::diagnostics
