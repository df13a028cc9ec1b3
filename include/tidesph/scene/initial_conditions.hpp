#pragma once
// Initial particles of a scene: random positions in each body's sphere from a GSL generator
// seeded by the scene (docs/physics.md §8), so a scene is reproducible on any rank count; a
// polytrope's from a stretched lattice, a file body's from its snapshot. A uniform body's points
// are uniform in the ball; an inverse_r body's are the same draws stretched radially, r = R s^(3/2)
// for a uniform point at R s, so that the enclosed mass grows as r^2.

#include <functional>
#include <limits>
#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/scene/polytrope.hpp"
#include "tidesph/scene/profile.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::scene {

struct InitialParticle {
  ParticleId id;
  Vec3 position;
  Vec3 velocity;
  double mass;
  double density;  // the body's density where the particle is: where docs/physics.md §2's h starts
  // Adiabatic EOS: the body's internal_energy plus the particle's share of the body's
  // blast_energy, per unit mass; NaN where the body sets none (the run takes the polytropic
  // relation at the settled density).
  double internal_energy = std::numeric_limits<double>::quiet_NaN();
};

// Every particle of the scene, ids 0..N-1 in body order. `draws`, if given, receives how many
// numbers the generator gave: with the seed, its whole state (a checkpoint keeps both).
std::vector<InitialParticle> initial_particles(const Scene& scene, std::uint64_t* draws = nullptr);

// `count` positions about the origin whose enclosed mass follows the polytrope's (a stretched
// close-packed lattice: low noise, no random draws).
std::vector<Vec3> polytrope_positions(const LaneEmden& solution, const Polytrope& star,
                                      std::int64_t count);
// A `layout: profile` body's profile, in the scene's units.
StellarProfile read_body_profile(const Scene& scene, const Body& body);

// The same lattice for any star: radius_at_mass_fraction(f) is the radius inside which the
// fraction f of its mass lies.
std::vector<Vec3> stretched_lattice(std::int64_t count,
                                    const std::function<double(double)>& radius_at_mass_fraction);

// The block of ids [first, last) that rank `rank` of `ranks` starts with.
std::pair<std::size_t, std::size_t> initial_block(std::size_t count, int rank, int ranks);

}  // namespace tidesph::scene
