#pragma once
// Global figures of one state: the time series' columns.

#include <array>
#include <cstdint>
#include <span>

#include "tidesph/core/particles.hpp"
#include "tidesph/domain/communicator.hpp"

namespace tidesph::diagnostics {

struct Totals {
  std::uint64_t n_gas = 0;
  double mass_gas = 0.0;
  double r80 = 0.0;     // radius about the centre of mass holding 80 % of the gas particles
  double e_kin = 0.0;   // sum m v^2 / 2
  double e_int = 0.0;   // sum m u(rho) (docs/physics.md §2)
  double e_grav = 0.0;  // (1/2) sum_i m_i phi_i, no self-energy (docs/physics.md §3)
  // sum m psi(x_i) in the point mass's potential, or what makes e_kin + e_ext its constant
  // where the pull depends on v (PointMass::energy_beyond_kinetic; docs/physics.md §7)
  double e_ext = 0.0;
  Vec3 momentum = Vec3::Zero();
  double lz = 0.0;  // sum m k (x v_y - y v_x), about the point mass at the origin (k: below)
  Vec3 center_of_mass = Vec3::Zero();
  double e_tot() const { return e_kin + e_int + e_grav + e_ext; }
};

// `specific_internal_energy`, `potential` (self-gravity) and `external_potential` are per local
// particle; an empty span means the module is off and contributes zero. `angular_momentum_factor`
// (k, per local particle; empty: 1) makes lz the point mass's conserved one where it is not
// m x v (PointMass::angular_momentum_factor).
Totals measure_totals(const domain::Communicator& comm, const Particles& particles,
                      std::span<const double> specific_internal_energy,
                      std::span<const double> potential,
                      std::span<const double> external_potential = {},
                      std::span<const double> angular_momentum_factor = {});

// The smallest radius about `center` within which at least ceil(fraction * n) particles lie.
// Found by bisection on the bits of the squared distance with integer counts, so it is exact
// and the same on every rank count.
double radius_enclosing(const domain::Communicator& comm, std::span<const Vec3> positions,
                        const Vec3& center, double fraction);

}  // namespace tidesph::diagnostics
