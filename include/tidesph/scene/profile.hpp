#pragma once
// A star from a tabulated profile (bodies.K.layout: profile): the plain-text profile that MESA
// writes (its header rows, then named columns), or a table of three unnamed columns r, rho, P.
// Pure functions of the file's text: no MPI.

#include <string>
#include <vector>

namespace tidesph::scene {

// MESA's solar units (its constants since release 15140): a profile's `mass` and `radius`
// columns are in them, its densities and pressures in cgs.
inline constexpr double mesa_solar_mass_g = 1.9884e33;
inline constexpr double mesa_solar_radius_cm = 6.957e10;

// The code's units in cgs (the scene's `units`), to which a MESA profile is converted.
struct ProfileUnits {
  double length_in_cm = 1.0;
  double mass_in_g = 1.0;
  double time_in_s = 1.0;
};

// The star, from its centre (r = 0, m = 0) to the profile's outermost row, in code units.
struct StellarProfile {
  std::vector<double> radius, mass, density, pressure;  // enclosed mass; rising in r and m

  double total_mass() const { return mass.back(); }
  double surface_radius() const { return radius.back(); }
  // The radius inside which the fraction f in [0, 1] of the mass lies: interpolated linearly in
  // m^(1/3) between rows, exact for a uniform core (m ~ r^3 at the centre).
  double radius_at_mass_fraction(double f) const;
  // Linear interpolation in r (the outermost row's value beyond it).
  double density_at(double r) const;
  double pressure_at(double r) const;
};

// Reads a profile. MESA's format: the last line of names before the numeric rows names the
// columns; it needs `radius` (in R_sun; or logR, log10 of it; or radius_cm) or `mass` (in M_sun;
// or mass_grams), or both, and `rho` or `logRho` (g / cm^3) and `pressure` or `logP`
// (dyn / cm^2); with one of radius and mass, the other follows from dm = 4 pi r^2 rho dr. Units
// convert to the code's through `units`. A file of three unnamed numeric columns is r, rho, P in
// code units. Rows may run surface to centre (MESA's order) or the other way. Throws
// InputError naming the file and what is wrong (a missing column, a row that is not numbers, a
// density or pressure that is not positive, radii or masses that do not rise together).
StellarProfile read_profile(const std::string& path, const ProfileUnits& units);

}  // namespace tidesph::scene
