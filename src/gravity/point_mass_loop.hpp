// The point masses' loop, compiled with the loops that use it into each clone
// (core/clones.hpp): included by tree_loops.hpp and direct_loops.hpp, and so without an include
// guard. The formulas are pair_formulas.hpp's on double (gravity::portable_lanes).

// Point masses j = 0..n at (x, y, z)[j] of mass m[j] on a target at t: each one's pull and
// potential into (ax, ay, az, phi)[j] (phi only `want_potential`), for lane_sum to add; `masked`:
// only those with beyond[j] != 0, the others 0. The direct sum's far chunks and the tree's far and
// beyond-clearance points.
template <bool masked>
void point_mass_loop(const double* __restrict x, const double* __restrict y,
                     const double* __restrict z, const double* __restrict m,
                     const double* __restrict beyond, std::size_t n, const double (&t)[3],
                     bool want_potential, double* __restrict ax, double* __restrict ay,
                     double* __restrict az, double* __restrict phi) {
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = x[k] - t[0], dy = y[k] - t[1], dz = z[k] - t[2];
    const PairTerms<double> p = point_mass_terms(dot3(dx, dy, dz, dx, dy, dz), m[k]);
    const bool acts = !masked || beyond[k] != 0.0;
    const double force = acts ? p.force : 0.0;
    ax[k] = force * dx;
    ay[k] = force * dy;
    az[k] = force * dz;
    if (want_potential) phi[k] = acts ? -p.depth : 0.0;
  }
}
