#pragma once
// Initial particles of a scene: uniform-random positions in each body's sphere from a GSL
// generator seeded by the scene (SPEC 8), so a scene is reproducible on any rank count.

#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::scene {

struct InitialParticle {
  ParticleId id;
  Vec3 position;
  Vec3 velocity;
  double mass;
  double density;  // the body's mean density: where SPEC 2's h starts
};

// Every particle of the scene, ids 0..N-1 in body order. `draws`, if given, receives how many
// numbers the generator gave: with the seed, its whole state (a checkpoint keeps both).
std::vector<InitialParticle> initial_particles(const Scene& scene, std::uint64_t* draws = nullptr);

// The block of ids [first, last) that rank `rank` of `ranks` starts with.
std::pair<std::size_t, std::size_t> initial_block(std::size_t count, int rank, int ranks);

}  // namespace tidesph::scene
