#include "tidesph/scene/initial_conditions.hpp"

#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace tidesph::scene {

std::vector<InitialParticle> initial_particles(const Scene& scene, std::uint64_t* draws) {
  std::uint64_t drawn = 0;
  std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)> rng(gsl_rng_alloc(gsl_rng_mt19937),
                                                         &gsl_rng_free);
  gsl_rng_set(rng.get(), static_cast<unsigned long>(scene.particles.seed));
  std::vector<InitialParticle> out;
  out.reserve(static_cast<std::size_t>(scene.particle_count()));
  ParticleId next = 0;
  for (const Body& body : scene.bodies) {
    const double mass = scene.particle_mass(body);
    const double body_mass = mass * static_cast<double>(body.count);
    const double volume = 4.0 * pi / 3.0 * body.radius * body.radius * body.radius;
    const double mean_density = body_mass / volume;
    const Vec3 center(body.center[0], body.center[1], body.center[2]);
    const Vec3 velocity(body.velocity[0], body.velocity[1], body.velocity[2]);
    const double u0 = body.internal_energy ? *body.internal_energy : std::nan("");
    const std::size_t first = out.size();
    for (std::int64_t k = 0; k < body.count; ++k) {
      Vec3 u;
      do {  // rejection from the cube: uniform in the unit ball
        for (int d = 0; d < 3; ++d) u[d] = 2.0 * gsl_rng_uniform(rng.get()) - 1.0;
        drawn += 3;
      } while (u.squaredNorm() >= 1.0);
      double density = mean_density;
      if (body.profile == Profile::inverse_r) {
        // rho = M / (2 pi R^2 r): M(< r) = M (r / R)^2
        const double s = u.norm();
        u *= std::sqrt(s);
        const double r = std::max(body.radius * s * std::sqrt(s), 1e-3 * body.radius);
        density = body_mass / (2.0 * pi * body.radius * body.radius * r);
      }
      out.push_back({next++, center + body.radius * u, velocity, mass, density, u0});
    }
    if (body.blast_energy > 0.0) {
      // Equal shares of the energy to the blast_particles nearest the centre (ties by id).
      std::vector<std::size_t> index(static_cast<std::size_t>(body.count));
      for (std::size_t k = 0; k < index.size(); ++k) index[k] = first + k;
      const auto nearest = index.begin() + body.blast_particles;
      std::partial_sort(index.begin(), nearest, index.end(), [&](std::size_t a, std::size_t b) {
        const double ra = (out[a].position - center).squaredNorm();
        const double rb = (out[b].position - center).squaredNorm();
        return ra < rb || (ra == rb && a < b);
      });
      const double share = body.blast_energy / (static_cast<double>(body.blast_particles) * mass);
      for (auto it = index.begin(); it != nearest; ++it) out[*it].internal_energy += share;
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
