#include "tidesph/scene/initial_conditions.hpp"

#include <gsl/gsl_rng.h>

#include <memory>

namespace tidesph::scene {

std::vector<InitialParticle> initial_particles(const Scene& scene, std::uint64_t* draws) {
  std::uint64_t drawn = 0;
  std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)> rng(gsl_rng_alloc(gsl_rng_mt19937),
                                                         &gsl_rng_free);
  gsl_rng_set(rng.get(), static_cast<unsigned long>(scene.particles.seed));
  const double mass = scene.particle_mass();
  std::vector<InitialParticle> out;
  out.reserve(static_cast<std::size_t>(scene.particle_count()));
  ParticleId next = 0;
  for (const Body& body : scene.bodies) {
    const double volume = 4.0 * pi / 3.0 * body.radius * body.radius * body.radius;
    const double mean_density = static_cast<double>(body.count) * mass / volume;
    const Vec3 center(body.center[0], body.center[1], body.center[2]);
    const Vec3 velocity(body.velocity[0], body.velocity[1], body.velocity[2]);
    for (std::int64_t k = 0; k < body.count; ++k) {
      Vec3 u;
      do {  // rejection from the cube: uniform in the unit ball
        for (int d = 0; d < 3; ++d) u[d] = 2.0 * gsl_rng_uniform(rng.get()) - 1.0;
        drawn += 3;
      } while (u.squaredNorm() >= 1.0);
      out.push_back({next++, center + body.radius * u, velocity, mass, mean_density});
    }
  }
  if (draws) *draws = drawn;
  return out;
}

std::pair<std::size_t, std::size_t> initial_block(std::size_t count, int rank, int ranks) {
  const auto r = static_cast<std::size_t>(rank);
  const auto p = static_cast<std::size_t>(ranks);
  return {count * r / p, count * (r + 1) / p};
}

}  // namespace tidesph::scene
