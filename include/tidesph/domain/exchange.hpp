#pragma once
// Every movement of particle data between ranks: migration to the owning domain, the ghost
// exchange for the SPH sums, and the allgather for direct gravity.

#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/domain/decomposition.hpp"
#include "tidesph/tree/octree.hpp"

namespace tidesph::domain {

// Sends each local particle to the rank that owns its position; afterwards the local particles
// are sorted by id and there are no ghosts.
void migrate_particles(const Communicator& comm, const Decomposition& decomposition,
                       Particles& particles);

// Replaces the ghosts by the particles of other ranks that the local sums can reach: particle j
// of rank B goes to rank A when its distance to A's bounding box is below
// q_max * max(h_j, largest h on A), which covers both the density cut (q_max h_j) and the
// viscosity and time-step cut (q_max h_i). Needs smoothing_length set on local particles.
// Returns the number of ghosts received.
std::size_t exchange_ghosts(const Communicator& comm, double q_max, Particles& particles);

// The cube around every rank's local particles: the same on every rank, so octrees built in it
// order particles alike everywhere.
tree::Cube global_cube(const Communicator& comm, const Particles& particles);

// Position, mass and h of every particle of every rank, sorted by id: direct gravity's sources.
struct GatheredParticles {
  std::vector<ParticleId> id;
  std::vector<Vec3> position;
  std::vector<double> mass;
  std::vector<double> smoothing_length;
};
GatheredParticles allgather_gravity_sources(const Communicator& comm, const Particles& particles);

}  // namespace tidesph::domain
