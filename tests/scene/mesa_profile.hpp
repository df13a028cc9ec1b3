#pragma once
// The n = 3 polytrope of M = R = 1 (G = 1) written as MESA writes a profile, for the tests of
// bodies.K.layout: profile: a header block (numbers, names, values), then column numbers, names
// and `rows` zones from the surface in, mass in M_sun, radius in R_sun, log10 of rho and P in
// cgs. The last zone sits just inside the surface (xi_1 (1 - 1e-6)), where MESA's would be the
// photosphere. `time_in_s` is the code's time unit under G = 1 and the Sun's units.

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tidesph/scene/polytrope.hpp"
#include "tidesph/scene/profile.hpp"

namespace tidesph::testing {

inline void write_n3_mesa_profile(const std::filesystem::path& path, int rows, double time_in_s) {
  const scene::LaneEmden n3(3.0);
  const scene::Polytrope star = scene::polytrope_of_mass_and_radius(n3, 1.0, 1.0, 1.0);
  const double density_unit = scene::mesa_solar_mass_g / std::pow(scene::mesa_solar_radius_cm, 3);
  const double pressure_unit =
      scene::mesa_solar_mass_g / (scene::mesa_solar_radius_cm * time_in_s * time_in_s);
  std::ofstream out(path);
  out << "  1  2  3\n  model_number  num_zones  star_age\n  1  " << rows << "  0.0\n\n";
  out << "  1  2  3  4  5\n  zone  mass  radius  logRho  logP\n";
  out.precision(17);
  for (int k = 0; k < rows; ++k) {
    const double xi = n3.surface() * (1.0 - 1e-6) * static_cast<double>(rows - k) / rows;
    const double r = xi * star.length_scale;
    const double rho = star.density(n3, r);
    const double p = star.pressure_constant * std::pow(rho, 4.0 / 3.0);
    out << k + 1 << " " << n3.mass_fraction(xi) << " " << r << " " << std::log10(rho * density_unit)
        << " " << std::log10(p * pressure_unit) << "\n";
  }
}

}  // namespace tidesph::testing
