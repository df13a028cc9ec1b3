// The gravity formulas of one pair and of one cell, written once over a lane type
// (core/lanes.hpp): a double in the portable loops, 8 doubles or 16 floats in the AVX-512 ones.
// No include guard: pair_lanes.hpp includes this once in each lane target's namespace.
// G = 1 throughout; d = x_j - x_i is the separation from the target to the source.

// One source's pull on a target, force * d, and the depth of its potential well there, the
// potential being -depth.
template <class Lane>
struct PairTerms {
  Lane force, depth;
};

// A point mass m at r^2 = |d|^2: force m / r^3, depth m / r.
template <class Lane>
TIDESPH_LANE_INLINE PairTerms<Lane> point_mass_terms(Lane r2, Lane m) {
  const Lane inv_r = inverse_sqrt(r2);
  const Lane m_inv_r = m * inv_r;
  return {m_inv_r * inv_r * inv_r, m_inv_r};
}

// A Gaussian cloud of mass m and 1/h (docs/physics.md §3, thesis 3.3.19-21), u = r / h:
//   force = m [erf(u) - (2/sqrt(pi)) u e^{-u^2}] / (u^3 h^3),
//   depth = m erf(u) / r, and m 2 / (sqrt(pi) h) at r = 0,
// from u^2 and the two transcendental values `ef` = erf(min(u, bounds.erf_ceiling)) and
// `e` = e^{-u^2}. Below u = series_below_u the bracket loses digits to cancellation and its series
// (to u^8, error < 1e-13) is taken; below u = 1e-8, erf(u) / u is 2 / sqrt(pi) to rounding and the
// limit is taken (1/u is infinite or NaN there). At r = 0 the pull is zero (d = 0). 1/r =
// (1/h) / u and the bracket over u^3 both follow from 1/u: one division a pair on double, none on
// the AVX-512 lanes.
template <class Lane>
TIDESPH_LANE_INLINE PairTerms<Lane> cloud_terms(Lane u2, Lane inv_h, Lane m, Lane ef, Lane e,
                                                const Root<Lane>& u) {
  const Lane two_over_sqrt_pi(2.0 / sqrt_pi);
  // (2/sqrt(pi)) (2/3 + u2 (-2/5 + u2 (1/7 + u2 (-1/27 + u2 / 132))))
  const Lane series =
      two_over_sqrt_pi *
      mul_add(
          u2,
          mul_add(u2,
                  mul_add(u2, mul_add(u2, Lane(1.0 / 132.0), Lane(-1.0 / 27.0)), Lane(1.0 / 7.0)),
                  Lane(-2.0 / 5.0)),
          Lane(2.0 / 3.0));
  const Lane inv_u3 = u.inverse * u.inverse * u.inverse;
  const Lane full = neg_mul_add(two_over_sqrt_pi * u.root, e, ef) * inv_u3;
  const Lane bracket = select(u2 < Lane(series_below_u * series_below_u), series, full);
  const Lane inv_h3 = inv_h * inv_h * inv_h;
  const Lane potential = select(u2 < Lane(1e-16), two_over_sqrt_pi * inv_h, ef * inv_h * u.inverse);
  return {m * inv_h3 * bracket, m * potential};
}

// The cloud's terms at r^2 = |d|^2. Branch-free: erf and exp run on every lane (libmvec has no
// masked forms) with their arguments clamped by `bounds` (made before the loop) into the range
// where libmvec stays vectorised: erf(6) is 1 in double precision, and e^-700 u is far below
// erf's ulp.
template <class Lane>
TIDESPH_LANE_INLINE PairTerms<Lane> softened_cloud_terms(Lane r2, Lane inv_h, Lane m,
                                                         const ArgumentBounds& bounds) {
  const Lane u2 = r2 * inv_h * inv_h;
  const Root<Lane> u = sqrt_and_inverse(u2);
  return cloud_terms(u2, inv_h, m, erf_of(min_of(u.root, Lane(bounds.erf_ceiling))),
                     gaussian(u2, bounds), u);
}

// The same terms, bit for bit, where the caller knows that every lane's u^2 = r^2 / h^2 is at
// least newtonian_beyond_u^2, without calling erf or exp: erf's argument is clamped to the
// ceiling there, whose value `erf_at_ceiling` the caller computed once, and (2/sqrt(pi)) u e^{-u^2}
// is below 3.3e-18 (at u = 6.5, less beyond), under a quarter ulp of erf's value (2.8e-17 for any
// value in [0.5, 1]), so the fused erf - (2/sqrt(pi)) u e is erf's value exactly, as with e = 0.
template <class Lane>
TIDESPH_LANE_INLINE PairTerms<Lane> far_cloud_terms(Lane u2, Lane inv_h, Lane m,
                                                    Lane erf_at_ceiling) {
  return cloud_terms(u2, inv_h, m, erf_at_ceiling, Lane(0.0), sqrt_and_inverse(u2));
}

// A cell's quadrupole moment Q (traceless, about its centre of mass).
template <class Lane>
struct Quadrupole {
  Lane xx, yy, zz, xy, xz, yz;
};

// A cell's pull (x, y, z) and its well's depth.
template <class Lane>
struct CellTerms {
  Lane x, y, z, depth;
};

// Monopole and quadrupole of a cell of mass m at d from the target (r = |d|):
//   depth = M / r + (1/2) d.Q.d / r^5,  pull = M d / r^3 - Q d / r^5 + (5/2) (d.Q.d) d / r^7.
template <class Lane>
TIDESPH_LANE_INLINE CellTerms<Lane> multipole_terms(Lane dx, Lane dy, Lane dz, Lane m,
                                                    const Quadrupole<Lane>& q) {
  const Lane inv_r = inverse_sqrt(dot3(dx, dy, dz, dx, dy, dz));
  const Lane inv_r2 = inv_r * inv_r;
  const Lane inv_r3 = inv_r * inv_r2;
  const Lane inv_r5 = inv_r3 * inv_r2;
  const Lane qx = dot3(q.xx, q.xy, q.xz, dx, dy, dz);
  const Lane qy = dot3(q.xy, q.yy, q.yz, dx, dy, dz);
  const Lane qz = dot3(q.xz, q.yz, q.zz, dx, dy, dz);
  const Lane dqd = dot3(dx, dy, dz, qx, qy, qz);
  const Lane radial = mul_add(m, inv_r3, (Lane(2.5) * dqd) * (inv_r5 * inv_r2));
  return {mul_sub(radial, dx, qx * inv_r5), mul_sub(radial, dy, qy * inv_r5),
          mul_sub(radial, dz, qz * inv_r5), mul_add(m, inv_r, (Lane(0.5) * dqd) * inv_r5)};
}

// 1/h_ij of symmetric softening, h_ij^2 = (h_i^2 + h_j^2) / 2.
template <class Lane>
TIDESPH_LANE_INLINE Lane symmetric_inverse_h(Lane h2_i, Lane h2_j) {
  return inverse_sqrt(Lane(0.5) * (h2_j + h2_i));
}
