#pragma once
// A star read from one of our snapshots (a relaxed star, layout: file): the gas particles and
// what their equilibrium depends on (gamma, K through c_s0, G). Read by one process alone,
// so every rank can read it while building the initial particles.

#include <string>
#include <vector>

#include "tidesph/core/particles.hpp"

namespace tidesph::io {

struct StarFile {
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<double> mass;
  std::vector<double> density;
  // The evolved u when the file's run was adiabatic; empty otherwise (its u followed rho).
  std::vector<double> internal_energy;
  double gamma = 0.0;
  double sound_speed0 = 0.0;  // c_s0: K = c_s0^2 / gamma (rho0 = 1)
  double gravitational_constant = 0.0;
  double time = 0.0;
  // The star's radius: the polytrope's or profile's R when the file's scene made one body, a
  // polytrope or a profile star; otherwise the largest distance of a particle from its centre of
  // mass.
  double radius = 0.0;

  double total_mass() const;
};

// Only the header, masses and radius (what a scene needs to validate a body) when `particles`
// is false. Throws InputError naming the file and what is missing or wrong.
StarFile read_star_file(const std::string& path, bool particles = true);

}  // namespace tidesph::io
