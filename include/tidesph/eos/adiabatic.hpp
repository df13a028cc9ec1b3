#pragma once
// The ideal gas whose specific internal energy u each particle evolves (hydro.eos = adiabatic):
// P = (gamma - 1) rho u, c_s^2 = gamma P / rho = gamma (gamma - 1) u. gamma > 1.

#include <cmath>

namespace tidesph::eos {

struct Adiabatic {
  double gamma = 5.0 / 3.0;

  double pressure(double density, double internal_energy) const {
    return (gamma - 1.0) * density * internal_energy;
  }
  double sound_speed_squared(double internal_energy) const {
    return gamma * (gamma - 1.0) * internal_energy;
  }
};

}  // namespace tidesph::eos
