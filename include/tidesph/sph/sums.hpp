#pragma once
// The SPH sums of SPEC 2 and 4 over local targets and local+ghost sources, found by an octree
// neighbour search. Pure functions: no MPI, no globals. Each target's neighbours are summed in
// the octree's slot order, (Morton key in `cube`, id): with the same cube on every rank the
// result does not depend on how particles are spread over ranks, nor on which extra ghosts are
// present (a source beyond every cut is never a neighbour).

#include <cstdint>
#include <limits>
#include <span>

#include "tidesph/core/particles.hpp"
#include "tidesph/tree/octree.hpp"

namespace tidesph::sph {

// Read-only view of the particles a rank can see: local [0, n_local) then ghosts.
struct SourceView {
  std::span<const ParticleId> id;
  std::span<const Vec3> position;
  std::span<const Vec3> velocity;
  std::span<const double> mass;
  std::span<const double> smoothing_length;
  std::size_t n_local = 0;
};

// What one pass computes. Density always; the rest when switched on.
struct NeighbourSettings {
  double q_max = 4.0;
  bool hydro = true;            // density gradient and rate
  bool viscosity = false;       // the seed's viscosity (needs hydro)
  double viscosity_softening = 0.1;
  bool step_bounds = false;     // pair bounds for dT3 and dT4
  double pair_separation_floor = 1.0;
};

// Outputs per local particle; spans of what is off may be empty.
struct NeighbourSums {
  // rho_i = sum_j m_j W(x_ij, h_j), self term included (3.3.13); the kernel is cut to zero
  // beyond q_max h_j, not renormalised (SPEC 2 decision).
  std::span<double> density;
  std::span<Vec3> density_gradient;  // grad rho_i = sum_j m_j grad_i W(x_ij, h_j) (3.3.14)
  std::span<double> density_rate;    // rho-dot_i = sum_j m_j v_ij . grad_i W(x_ij, h_j) (3.3.3)
  // The seed's artificial viscosity (SPEC 4, thesis 3.3.23-26) is added here:
  // a_i -= sum_j (x_j - x_i) q_ji, q_ji = [((x_ij.v_ij)/(x_ij^2 + s^2 h_i^2))^2 -
  // rhodot_i/(3 rho_i)] exp(-(x_ij/h_i)^2), over j with 0 < x_ij < q_max h_i, zero for receding
  // pairs, expanding flow (rhodot_i < 0) and negative q. s = 0 is the seed's exact form; s > 0
  // Monaghan's softened denominator (SPEC 6, allowed regularisation).
  std::span<Vec3> acceleration;
  // Pair bounds for dT3 and dT4 (SPEC 6 decisions): over ordered pairs (i, j) inside q_max h_i
  // and (j, i) inside q_max h_j, separations floored at floor * (that particle's h):
  //   approach_time_i = min floored separation / |v_ij|  (dT3 / FRCV)
  //   separation_i    = min floored separation (divided by c_s(i) this bounds dT4 / FHCV)
  std::span<double> approach_time;
  std::span<double> separation;
  // Pairs inside the density cut plus pairs inside the viscosity cut: the load-balance weight.
  std::span<double> interactions;
};

// One pass over every local target's neighbours j, those with x_ij < q_max max(h_i, h_j).
// `cube` must hold every position (the same cube on every rank keeps sums rank-independent).
void sum_neighbours(const SourceView& sources, const tree::Cube& cube,
                    const NeighbourSettings& settings, const NeighbourSums& out);

inline constexpr double no_bound = std::numeric_limits<double>::infinity();

}  // namespace tidesph::sph
