#pragma once
// Direct O(N^2) self-gravity: every local target against every particle (docs/physics.md §3). Pure:
// the sources are whatever the caller gathered, all of them in ascending id on every rank; they are
// summed in chunks of 256 in Morton order (ties by id) within the cube around them all, so the
// sum order is the same on every rank count. A chunk whose box lies beyond u = 6.5 of its
// largest h (with symmetric softening, of the larger of that and the target's h) pulls as point
// masses (exact to rounding there); the others by the vectorised softened pair
// (softened_cloud_terms). A target among the sources must be given at its source's position.

#include <span>

#include "tidesph/core/particles.hpp"

namespace tidesph::gravity {

struct GravitySources {
  std::span<const ParticleId> id;  // ascending
  std::span<const Vec3> position;
  std::span<const double> mass;
  std::span<const double> smoothing_length;
};

// Adds the pull of every source except the target itself (matched by id) to `acceleration`.
// When `potential` is not empty it receives phi_i = sum_{j != i} phi_j(x_i) (no self-energy).
// With `target_h` (the conservative formulation) each pair is softened by the symmetric
// h_ij = sqrt((h_i^2 + h_j^2) / 2) in place of the source's h_j, so the pull of j on i is
// minus that of i on j; h_ij is the seed's h when the two are equal. Where the CPU has AVX-512
// the pairs run in hand-written loops (src/gravity/pair_lanes.hpp), a few ulp from the
// portable ones; `portable_kernels` forces those (the tests compare the two).
void add_direct_gravity(const GravitySources& sources, std::span<const ParticleId> target_id,
                        std::span<const Vec3> target_position, double gravitational_constant,
                        std::span<Vec3> acceleration, std::span<double> potential,
                        std::span<const double> target_h = {}, bool portable_kernels = false);

}  // namespace tidesph::gravity
