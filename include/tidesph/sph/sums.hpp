#pragma once
// The SPH sums of SPEC 2 and 4 over local targets and local+ghost sources. Pure functions: no
// MPI, no globals. Every sum runs over sources in ascending global id (`order`), so its result
// does not depend on how particles are spread over ranks, nor on which extra ghosts are present
// (a source beyond the kernel's cut adds nothing).

#include <cstdint>
#include <limits>
#include <span>

#include "tidesph/core/particles.hpp"

namespace tidesph::sph {

// Read-only view of the particles a rank can see: local [0, n_local) then ghosts.
struct SourceView {
  std::span<const ParticleId> id;
  std::span<const Vec3> position;
  std::span<const Vec3> velocity;
  std::span<const double> mass;
  std::span<const double> smoothing_length;
  std::span<const std::uint32_t> order;  // every index, ascending global id
  std::size_t n_local = 0;
};

// Output of the density pass, per local particle.
struct DensitySums {
  std::span<double> density;           // rho_i = sum_j m_j W(x_ij, h_j), self term included (3.3.13)
  std::span<Vec3> density_gradient;    // grad rho_i = sum_j m_j grad_i W(x_ij, h_j) (3.3.14)
  std::span<double> density_rate;      // rho-dot_i = sum_j m_j v_ij . grad_i W(x_ij, h_j) (3.3.3)
  std::span<double> interactions;      // pairs inside the cut, for the load balance
};

// Density, and with `with_hydro` its gradient and rate. The kernel is cut to zero beyond
// q_max h_j, not renormalised (SPEC 2 decision).
void sum_density(const SourceView& sources, double q_max, bool with_hydro, const DensitySums& out);

// The seed's artificial viscosity (SPEC 4, thesis 3.3.23-26), accumulated into `acceleration`:
// a_i -= sum_j (x_j - x_i) q_ji, q_ji = [((x_ij.v_ij)/(x_ij^2 + s^2 h_i^2))^2 - rhodot_i/(3 rho_i)]
// * exp(-(x_ij/h_i)^2), over j with x_ij < q_max h_i, zero for receding pairs, expanding flow and
// negative q. `softening` s = 0 is the seed's exact form; s > 0 is Monaghan's softened
// denominator (SPEC 6, allowed regularisation).
void add_seed_viscosity(const SourceView& sources, std::span<const double> density,
                        std::span<const double> density_rate, double q_max, double softening,
                        std::span<Vec3> acceleration, std::span<double> interactions);

// Per-particle bounds for the pair time-step criteria dT3 and dT4 (SPEC 6 decisions): over
// ordered neighbour pairs (i, j) with x_ij < q_max h_i, separations floored at floor * h_i.
// Particle i's bounds take both the pairs (i, j) inside its own cut and the pairs (j, i) inside
// j's, each floored with its own h, so that the minimum over particles is the minimum over all
// ordered pairs however they are spread over ranks.
struct PairStepBounds {
  // min over pairs containing i of floored separation / |v_ij|  (dT3 / FRCV)
  std::span<double> approach_time;
  // min over pairs containing i of floored separation; divided by c_s(i) this bounds dT4 / FHCV,
  // and the minimum over all particles is min over pairs of separation / max(c_s(i), c_s(j)).
  std::span<double> separation;
};
void pair_step_bounds(const SourceView& sources, double q_max, double floor,
                      const PairStepBounds& out);

inline constexpr double no_bound = std::numeric_limits<double>::infinity();

}  // namespace tidesph::sph
