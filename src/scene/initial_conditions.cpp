#include "tidesph/scene/initial_conditions.hpp"

#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "tidesph/io/star_file.hpp"
#include "tidesph/scene/polytrope.hpp"
#include "tidesph/scene/profile.hpp"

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
    if (body.layout == Layout::polytrope) {
      const LaneEmden solution(1.0 / (scene.hydro.gamma - 1.0));
      const Polytrope star =
          polytrope_of_mass_and_radius(solution, scene.units.G, body_mass, body.radius);
      for (const Vec3& x : polytrope_positions(solution, star, body.count))
        out.push_back({next++, center + x, velocity, mass, star.density(solution, x.norm()), u0});
    } else if (body.layout == Layout::profile) {
      const StellarProfile star = read_body_profile(scene, body);
      const auto positions =
          stretched_lattice(body.count, [&](double f) { return star.radius_at_mass_fraction(f); });
      for (const Vec3& x : positions) {
        const double r = x.norm(), rho = star.density_at(r);
        const double u = star.pressure_at(r) / ((scene.hydro.gamma - 1.0) * rho);
        out.push_back({next++, center + x, velocity, mass, rho, u});
      }
    } else if (body.layout == Layout::file) {
      // The file's star about its centre of mass, at rest in its own frame, moved to the body's
      // centre and velocity.
      const io::StarFile star = io::read_star_file(body.file);
      Vec3 com = Vec3::Zero(), com_velocity = Vec3::Zero();
      const double total = star.total_mass();
      for (std::size_t k = 0; k < star.mass.size(); ++k) {
        com += (star.mass[k] / total) * star.position[k];
        com_velocity += (star.mass[k] / total) * star.velocity[k];
      }
      // u: the body's, else the file's evolved one (same gamma), else the file's pressure with
      // this gamma: (gamma(file) - 1) rho u(file) where the file has u (a star of any entropy
      // profile), else K rho^gamma(file) (the run's polytropic relation when they agree).
      const bool same_gamma = std::abs(star.gamma - scene.hydro.gamma) <= 1e-12 * star.gamma;
      const double file_k = star.sound_speed0 * star.sound_speed0 / star.gamma;
      for (std::size_t k = 0; k < star.mass.size(); ++k) {
        const bool has_u = !star.internal_energy.empty();
        const double u =
            body.internal_energy  ? *body.internal_energy
            : has_u && same_gamma ? star.internal_energy[k]
            : has_u ? (star.gamma - 1.0) * star.internal_energy[k] / (scene.hydro.gamma - 1.0)
            : same_gamma
                ? std::nan("")
                : file_k * std::pow(star.density[k], star.gamma - 1.0) / (scene.hydro.gamma - 1.0);
        out.push_back({next++, center + (star.position[k] - com),
                       velocity + (star.velocity[k] - com_velocity), star.mass[k], star.density[k],
                       u});
      }
    }
    for (std::int64_t k = 0; body.layout == Layout::random && k < body.count; ++k) {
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

StellarProfile read_body_profile(const Scene& scene, const Body& body) {
  return read_profile(body.file,
                      {scene.units.length_in_cm, scene.units.mass_in_g, scene.units.time_in_s()});
}

std::vector<Vec3> polytrope_positions(const LaneEmden& solution, const Polytrope& star,
                                      std::int64_t count) {
  return stretched_lattice(
      count, [&](double f) { return star.length_scale * solution.xi_at_mass_fraction(f); });
}

std::vector<Vec3> stretched_lattice(std::int64_t count,
                                    const std::function<double(double)>& radius_at_mass_fraction) {
  // Face-centred cubic points (the close packing, which SPH keeps stable) in the unit ball,
  // spaced for about 10 % more than needed, the `count` nearest the centre kept (ties in the
  // order generated). The k-th of them by radius goes to the radius holding the mass fraction
  // (k + 1/2) / count along its own direction: the enclosed mass follows the star's exactly
  // and the directions keep the lattice's even spread.
  const auto n = static_cast<std::size_t>(count);
  std::vector<Vec3> points;
  for (double margin = 1.1; points.size() < n; margin *= 1.1) {
    points.clear();
    const double a = std::cbrt(16.0 * pi / (3.0 * margin * static_cast<double>(count)));
    const int cells = static_cast<int>(std::ceil(1.0 / a)) + 1;
    const Vec3 basis[4] = {{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
    for (int i = -cells; i <= cells; ++i)
      for (int j = -cells; j <= cells; ++j)
        for (int k = -cells; k <= cells; ++k)
          for (const Vec3& b : basis) {
            // Offset by a quarter cell: no point at the centre nor on a coordinate plane.
            const Vec3 x = a * (Vec3(i + 0.25, j + 0.25, k + 0.25) + b);
            if (x.squaredNorm() <= 1.0) points.push_back(x);
          }
  }
  std::vector<std::size_t> order(points.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return points[p].squaredNorm() < points[q].squaredNorm();
  });
  std::vector<Vec3> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& x = points[order[k]];
    const double s = x.norm();
    const double r =
        radius_at_mass_fraction((static_cast<double>(k) + 0.5) / static_cast<double>(n));
    out[k] = s > 0.0 ? Vec3((r / s) * x) : Vec3::Zero();
  }
  return out;
}

std::pair<std::size_t, std::size_t> initial_block(std::size_t count, int rank, int ranks) {
  const auto r = static_cast<std::size_t>(rank);
  const auto p = static_cast<std::size_t>(ranks);
  return {count * r / p, count * (r + 1) / p};
}

}  // namespace tidesph::scene
