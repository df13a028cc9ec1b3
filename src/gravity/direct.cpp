#include "tidesph/gravity/direct.hpp"

#include "tidesph/gravity/softened_pair.hpp"

namespace tidesph::gravity {

void add_direct_gravity(const GravitySources& sources, std::span<const ParticleId> target_id,
                        std::span<const Vec3> target_position, double gravitational_constant,
                        std::span<Vec3> acceleration, std::span<double> potential) {
  const std::size_t n_sources = sources.id.size();
  const bool want_potential = !potential.empty();
  for (std::size_t i = 0; i < target_id.size(); ++i) {
    const Vec3 xi = target_position[i];
    Vec3 a = Vec3::Zero();
    double phi = 0.0;
    for (std::size_t j = 0; j < n_sources; ++j) {
      if (sources.id[j] == target_id[i]) continue;
      const Vec3 xij = xi - sources.position[j];
      a += softened_acceleration(xij, sources.mass[j], sources.smoothing_length[j],
                                 gravitational_constant);
      if (want_potential)
        phi += softened_potential(xij.norm(), sources.mass[j], sources.smoothing_length[j],
                                  gravitational_constant);
    }
    acceleration[i] += a;
    if (want_potential) potential[i] = phi;
  }
}

}  // namespace tidesph::gravity
