#include "tidesph/gravity/direct.hpp"

#include <cmath>

#include "tidesph/gravity/softened_pair.hpp"

namespace tidesph::gravity {

void add_direct_gravity(const GravitySources& sources, std::span<const ParticleId> target_id,
                        std::span<const Vec3> target_position, double gravitational_constant,
                        std::span<Vec3> acceleration, std::span<double> potential,
                        std::span<const double> target_h) {
  const std::size_t n_sources = sources.id.size();
  const bool want_potential = !potential.empty();
  const bool symmetric = !target_h.empty();
  for (std::size_t i = 0; i < target_id.size(); ++i) {
    const Vec3 xi = target_position[i];
    const double hi2 = symmetric ? target_h[i] * target_h[i] : 0.0;
    Vec3 a = Vec3::Zero();
    double phi = 0.0;
    for (std::size_t j = 0; j < n_sources; ++j) {
      if (sources.id[j] == target_id[i]) continue;
      const Vec3 xij = xi - sources.position[j];
      const double hj = sources.smoothing_length[j];
      const double h = symmetric ? std::sqrt(0.5 * (hi2 + hj * hj)) : hj;
      a += softened_acceleration(xij, sources.mass[j], h, gravitational_constant);
      if (want_potential)
        phi += softened_potential(xij.norm(), sources.mass[j], h, gravitational_constant);
    }
    acceleration[i] += a;
    if (want_potential) potential[i] = phi;
  }
}

}  // namespace tidesph::gravity
