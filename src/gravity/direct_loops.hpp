// The direct sum's loops over the sources for one target (direct.cpp has the sources), compiled
// once per clone (core/clones.hpp): included by direct.cpp alone, through
// core/clone_regions.inc, and so without an include guard.

#include "point_mass_loop.hpp"

// One chunk's terms for the target at (x, y, z) of id `self` (its own term, if the chunk holds
// it, is dropped). `target_h2` > 0: symmetric softening by h_ij.
void softened_chunk(const Sources& s, std::size_t begin, double x, double y, double z,
                    ParticleId self, double target_h2, bool want_potential, Terms& out) {
  const double* __restrict sx = s.x.data() + begin;
  const double* __restrict sy = s.y.data() + begin;
  const double* __restrict sz = s.z.data() + begin;
  const double* __restrict sm = s.m.data() + begin;
  const double* __restrict sinv_h = s.inv_h.data() + begin;
  const double* __restrict sh2 = s.h2.data() + begin;
  const ParticleId* __restrict sid = s.id.data() + begin;
  double* __restrict ax = out.ax;
  double* __restrict ay = out.ay;
  double* __restrict az = out.az;
  double* __restrict phi = out.phi;
  const bool symmetric = target_h2 > 0.0;
  const ArgumentBounds bounds;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < chunk; ++k) {
    const double dx = sx[k] - x, dy = sy[k] - y, dz = sz[k] - z;
    const double inv_h = symmetric ? symmetric_inverse_h(target_h2, sh2[k]) : sinv_h[k];
    const PairTerms<double> t =
        softened_cloud_terms(dot3(dx, dy, dz, dx, dy, dz), inv_h, sm[k], bounds);
    const double force = sid[k] == self ? 0.0 : t.force;
    ax[k] = force * dx;
    ay[k] = force * dy;
    az[k] = force * dz;
    if (want_potential) phi[k] = sid[k] == self ? 0.0 : -t.depth;
  }
}

// A chunk whose every pair is beyond u = newtonian_beyond_u: point masses, no erf or exp. It
// never holds the target itself (which lies inside its own chunk's box).
void newtonian_chunk(const Sources& s, std::size_t begin, double x, double y, double z,
                     bool want_potential, Terms& out) {
  const double t[3] = {x, y, z};
  point_mass_loop<false>(s.x.data() + begin, s.y.data() + begin, s.z.data() + begin,
                         s.m.data() + begin, nullptr, chunk, t, want_potential, out.ax, out.ay,
                         out.az, out.phi);
}

// One target's pull and potential from every source: every chunk in the same order on any rank
// count, in lane_sum's fixed lanes. `target_h` > 0: symmetric softening by h_ij.
TargetTotals target_terms(const Sources& s, const double (&position)[3], ParticleId self,
                          double target_h, bool want_potential, Terms& terms) {
  const double h2 = target_h * target_h;
  LaneSum ax, ay, az, phi;
  for (std::size_t c = 0; c < s.box.size(); ++c) {
    const std::size_t begin = c * chunk;
    if (all_newtonian(s, c, position, target_h))
      newtonian_chunk(s, begin, position[0], position[1], position[2], want_potential, terms);
    else
      softened_chunk(s, begin, position[0], position[1], position[2], self, h2, want_potential,
                     terms);
    ax.add(terms.ax, chunk);
    ay.add(terms.ay, chunk);
    az.add(terms.az, chunk);
    if (want_potential) phi.add(terms.phi, chunk);
  }
  return {Vec3(ax.total(), ay.total(), az.total()), want_potential ? phi.total() : 0.0};
}
