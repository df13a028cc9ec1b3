#pragma once
// The seed's barotropic EOS: P = K rho^gamma, c_s^2 = c_s0^2 (rho/rho0)^(gamma-1) (docs/physics.md
// §2, thesis 3.3.1-2 and 3.3.15-16). rho0 = 1 in code units.

#include <cmath>

namespace tidesph::eos {

struct Polytropic {
  double gamma = 4.0 / 3.0;
  double reference_sound_speed = 0.45;  // c_s0, the sound speed at rho0 = 1
  double reference_density = 1.0;

  double sound_speed_squared(double density) const {
    if (gamma == 1.0) return reference_sound_speed * reference_sound_speed;
    return reference_sound_speed * reference_sound_speed *
           std::pow(density / reference_density, gamma - 1.0);
  }
  double sound_speed(double density) const { return std::sqrt(sound_speed_squared(density)); }

  // Specific internal energy for the energy budget: c_s^2 / (gamma (gamma - 1)), and at
  // gamma = 1 the isothermal work integral c_s0^2 ln(rho / rho0) (docs/physics.md §2).
  double specific_internal_energy(double density) const {
    if (gamma == 1.0)
      return reference_sound_speed * reference_sound_speed * std::log(density / reference_density);
    return sound_speed_squared(density) / (gamma * (gamma - 1.0));
  }
};

}  // namespace tidesph::eos
