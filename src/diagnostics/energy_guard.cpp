#include "tidesph/diagnostics/energy_guard.hpp"

#include <algorithm>
#include <sstream>

namespace tidesph::diagnostics {

std::optional<std::string> EnergyGuard::observe(double time, double energy, double scale) {
  const double previous_scale = previous_scale_;
  previous_scale_ = scale;
  // A low state with no energy scale (nothing moves, pulls or presses) cannot judge a rise: the
  // next state takes its place.
  if (!seen_ || energy < low_energy_ || !(low_scale_ > 0.0)) {
    seen_ = true;
    low_energy_ = energy;
    low_scale_ = scale;
    low_time_ = time;
    return std::nullopt;
  }
  const double reference = std::max(low_scale_, previous_scale);
  const double ratio = (energy - low_energy_) / reference;
  largest_ratio_ = std::max(largest_ratio_, ratio);
  if (factor_ <= 0.0 || ratio <= factor_) return std::nullopt;
  std::ostringstream msg;
  msg.precision(6);
  msg << "total energy e_tot + e_absorbed rose to " << energy << " at t = " << time << ", "
      << ratio << " times the energy scale " << reference
      << " (e_kin + e_int + |e_grav| + |e_ext|) above its lowest value " << low_energy_
      << " (t = " << low_time_ << "), over time.energy_guard = " << factor_
      << ": steps too long for the forces (a runaway, or an energy error as large as the"
      << " energies in play)";
  return msg.str();
}

}  // namespace tidesph::diagnostics
