// The gravity tree walk's sums over one target's interaction lists (tree_kernels.hpp has the
// lists), compiled once per clone (core/clones.hpp): included by tree_kernels.hpp alone,
// through core/clone_regions.inc, and so without an include guard.

#include "point_mass_loop.hpp"

// Each near point's 1/h, or with symmetric softening 1/h_ij for the target of squared h
// `target_h2`.
void near_softening(Lists& l, bool symmetric, double target_h2) {
  const std::size_t n = l.n_near;
  const std::uint32_t* __restrict near = l.near.data();
  const double* __restrict h2 = l.ph2.data();
  const double* __restrict own = l.pinv_h.data();
  double* __restrict inv_h = l.near_inv_h.data();
  if (symmetric) {
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) inv_h[k] = symmetric_inverse_h(target_h2, h2[near[k]]);
  } else {
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) inv_h[k] = own[near[k]];
  }
}

// Pull of the near points on a target at (x, y, z) (docs/physics.md §3, softened_cloud_terms), with
// no potential from the target itself (slot `self`).
Pull near_terms(Lists& l, double x, double y, double z, std::uint32_t self, bool want_potential) {
  const std::size_t n = l.n_near;
  const std::uint32_t* __restrict near = l.near.data();
  const double* __restrict px = l.px.data();
  const double* __restrict py = l.py.data();
  const double* __restrict pz = l.pz.data();
  const double* __restrict pm = l.pm.data();
  const double* __restrict inv_h = l.near_inv_h.data();
  const std::uint32_t* __restrict pslot = l.pslot.data();
  double* __restrict ax = l.ax.data();
  double* __restrict ay = l.ay.data();
  double* __restrict az = l.az.data();
  double* __restrict phi = l.phi.data();
  const ArgumentBounds bounds;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = near[k];
    const double dx = px[j] - x, dy = py[j] - y, dz = pz[j] - z;
    const double m = pm[j];
    const bool is_self = pslot[j] == self;
    const PairTerms<double> t =
        softened_cloud_terms(dot3(dx, dy, dz, dx, dy, dz), inv_h[k], m, bounds);
    ax[k] = t.force * dx;
    ay[k] = t.force * dy;
    az[k] = t.force * dz;
    if (want_potential) phi[k] = is_self ? 0.0 : -t.depth;
  }
  return summed(l, n, want_potential);
}

// Points beyond their clearance of a target at (x, y, z) (l.beyond, from split_points) act as
// point masses; the near ones (the target itself at r = 0 among them) are computed and dropped.
Pull beyond_terms(Lists& l, double x, double y, double z, bool want_potential) {
  const double t[3] = {x, y, z};
  point_mass_loop<true>(l.px.data(), l.py.data(), l.pz.data(), l.pm.data(), l.beyond.data(),
                        l.n_points, t, want_potential, l.ax.data(), l.ay.data(), l.az.data(),
                        l.phi.data());
  return summed(l, l.n_points, want_potential);
}

// Point masses: phi = -G m / r, a = G m d / r^3 (d = x_j - x): the bucket's far points.
Pull far_terms(Lists& l, double x, double y, double z, bool want_potential) {
  const double t[3] = {x, y, z};
  point_mass_loop<false>(l.fx.data(), l.fy.data(), l.fz.data(), l.fm.data(), nullptr, l.n_far, t,
                         want_potential, l.ax.data(), l.ay.data(), l.az.data(), l.phi.data());
  return summed(l, l.n_far, want_potential);
}

// Monopole and quadrupole of far cells (multipole_terms).
Pull cell_terms(Lists& l, double x, double y, double z, bool want_potential) {
  const std::size_t n = l.n_cells;
  const double* __restrict cx = l.cx.data();
  const double* __restrict cy = l.cy.data();
  const double* __restrict cz = l.cz.data();
  const double* __restrict cm = l.cm.data();
  const double* __restrict qxx = l.qxx.data();
  const double* __restrict qyy = l.qyy.data();
  const double* __restrict qzz = l.qzz.data();
  const double* __restrict qxy = l.qxy.data();
  const double* __restrict qxz = l.qxz.data();
  const double* __restrict qyz = l.qyz.data();
  double* __restrict ax = l.ax.data();
  double* __restrict ay = l.ay.data();
  double* __restrict az = l.az.data();
  double* __restrict phi = l.phi.data();
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const CellTerms<double> t = multipole_terms(cx[k] - x, cy[k] - y, cz[k] - z, cm[k],
                                                {qxx[k], qyy[k], qzz[k], qxy[k], qxz[k], qyz[k]});
    ax[k] = t.x;
    ay[k] = t.y;
    az[k] = t.z;
    if (want_potential) phi[k] = -t.depth;
  }
  return summed(l, n, want_potential);
}
