#include "tidesph/gravity/tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/gravity/softened_pair.hpp"

#include "pair_avx512.hpp"

namespace tidesph::gravity {

// Named, not anonymous: GCC 12 does not vectorise multi-versioned functions of internal
// linkage (and a function taking a type of internal linkage has internal linkage).
namespace walk_kernels {

// One bucket's interaction lists, as structures of arrays.
struct Lists {
  // Points within reach of some target of the bucket: for each target, split into exact
  // softened pairs and point masses (split_points, or split_and_beyond_avx512, below).
  std::vector<double> px, py, pz, pm, pinv_h, ph2, pclear2;
  std::vector<std::uint32_t> pslot;
  // Per target: the points within their softening clearance of it (exact softened pairs), as
  // indices padded to a multiple of 16 by the index of a massless point far away, and their
  // 1/h (1/h_ij with symmetric softening). The others act on it as point masses.
  std::vector<std::uint32_t> near;
  std::vector<double> near_inv_h;
  std::size_t n_near = 0;
  // Per point, for the same target: 1 where it acts as a point mass, 0 where it is near
  // (written by split_points only: the AVX-512 path takes the point masses in the same pass).
  std::vector<double> beyond;
  // Cells: monopole and quadrupole.
  std::vector<double> cx, cy, cz, cm, qxx, qyy, qzz, qxy, qxz, qyz;
  // Far points: point masses (beyond the softening clearance of every target).
  std::vector<double> fx, fy, fz, fm;
  // Per-interaction results of one target.
  std::vector<double> ax, ay, az, phi;
  std::size_t n_points = 0, n_cells = 0, n_far = 0;

  void clear() { n_points = n_cells = n_far = 0; }
  template <class... V>
  static void grow(std::size_t n, V&... v) {
    (v.resize(n), ...);
  }
  void add_point(double x, double y, double z, double m, double h, double clear2,
                 std::uint32_t slot) {
    add_point(x, y, z, m, 1.0 / h, h * h, clear2, slot);
  }
  void add_point(double x, double y, double z, double m, double inv_h, double h2, double clear2,
                 std::uint32_t slot) {
    if (n_points == px.size()) grow(2 * n_points + 64, px, py, pz, pm, pinv_h, ph2, pclear2, pslot);
    px[n_points] = x;
    py[n_points] = y;
    pz[n_points] = z;
    pm[n_points] = m;
    pinv_h[n_points] = inv_h;
    ph2[n_points] = h2;
    pclear2[n_points] = clear2;
    pslot[n_points] = slot;
    ++n_points;
  }
  // Room for `more` cells past the current ones (whole-vector stores).
  void reserve_cells(std::size_t more) {
    if (n_cells + more > cx.size())
      grow(2 * (n_cells + more) + 64, cx, cy, cz, cm, qxx, qyy, qzz, qxy, qxz, qyz);
  }
  // Room for `more` points and far points past the current ones (whole-vector stores).
  void reserve_points(std::size_t more) {
    if (n_points + more > px.size())
      grow(2 * (n_points + more) + 64, px, py, pz, pm, pinv_h, ph2, pclear2, pslot);
    if (n_far + more > fx.size()) grow(2 * (n_far + more) + 64, fx, fy, fz, fm);
  }
  void add_cell(const double (&com)[3], double m, const double (&q)[6]) {
    if (n_cells == cx.size()) grow(2 * n_cells + 64, cx, cy, cz, cm, qxx, qyy, qzz, qxy, qxz, qyz);
    cx[n_cells] = com[0];
    cy[n_cells] = com[1];
    cz[n_cells] = com[2];
    cm[n_cells] = m;
    qxx[n_cells] = q[0];
    qyy[n_cells] = q[1];
    qzz[n_cells] = q[2];
    qxy[n_cells] = q[3];
    qxz[n_cells] = q[4];
    qyz[n_cells] = q[5];
    ++n_cells;
  }
  void add_far(const double (&x)[3], double m) {
    if (n_far == fx.size()) grow(2 * n_far + 64, fx, fy, fz, fm);
    fx[n_far] = x[0];
    fy[n_far] = x[1];
    fz[n_far] = x[2];
    fm[n_far] = m;
    ++n_far;
  }
  // Massless entries far away up to a multiple of 16 (the loops run 16 wide): their terms are
  // exactly zero, and no scalar remainder (with scalar erf and exp) runs. One point more, past
  // n_points, pads the near indices.
  void pad() {
    const double far[3] = {1e150, 1e150, 1e150};
    const double none[6] = {0, 0, 0, 0, 0, 0};
    while (n_points % 16 != 0) add_point(far[0], far[1], far[2], 0.0, 1.0, 0.0, 0xffffffffu);
    add_point(far[0], far[1], far[2], 0.0, 1.0, 0.0, 0xffffffffu);
    --n_points;
    while (n_cells % 16 != 0) add_cell(far, 0.0, none);
    while (n_far % 16 != 0) add_far(far, 0.0);
  }
  void fit_results() {
    pad();
    const std::size_t n = std::max({n_points, n_cells, n_far});
    if (ax.size() < n) grow(n + n / 2, ax, ay, az, phi);
    if (near.size() < n_points + 16) grow(n_points + n_points / 2 + 16, near, near_inv_h, beyond);
  }
};

// Sums of one target's terms: acceleration / G and potential / G.
struct Pull {
  Vec3 acceleration;
  double potential;
};

// The sums of the first n per-interaction results, in lane_sum's fixed order.
inline Pull summed(const Lists& l, std::size_t n, bool want_potential) {
  return {Vec3(lane_sum(l.ax.data(), n), lane_sum(l.ay.data(), n), lane_sum(l.az.data(), n)),
          want_potential ? lane_sum(l.phi.data(), n) : 0.0};
}

// The squared distance from a target beyond which a point of squared clearance `clear2` acts
// on it as a point mass, half * clear2 + target: the walk's test for the bucket, applied to one
// target (half = 1 and target = 0; with symmetric softening the squared clearances average:
// half = 0.5 and target = half the target's). Exact either way, fused or not.
struct Clearance {
  double half, target;
  Clearance(bool symmetric, double target_clear2)
      : half(symmetric ? 0.5 : 1.0), target(symmetric ? 0.5 * target_clear2 : 0.0) {}
  double of(double clear2) const { return half * clear2 + target; }
};

// Pads the n near indices to a multiple of 16 by the massless point past n_points.
inline void pad_near(Lists& l, std::size_t n) {
  l.n_near = (n + 15) / 16 * 16;
  for (std::size_t k = n; k < l.n_near; ++k) l.near[k] = static_cast<std::uint32_t>(l.n_points);
}

// Lists the points within their clearance of a target at (x, y, z), and marks the others in
// l.beyond. The walk's near points are those within reach of some target of the bucket; for
// one target three in four of them lie beyond (tidal-v3 at 10^5: 153 of 618 are near it), and
// those cost no erf or exp. Portable form: every index written, counted only when kept; not
// multi-versioned, so r^2 is rounded unfused, as the AVX-512 form rounds it.
void split_points(Lists& l, double x, double y, double z, const Clearance& clearance) {
  std::size_t a = 0;
  for (std::size_t k = 0; k < l.n_points; ++k) {
    const double dx = l.px[k] - x, dy = l.py[k] - y, dz = l.pz[k] - z;
    const bool near = dx * dx + dy * dy + dz * dz <= clearance.of(l.pclear2[k]);
    l.near[a] = static_cast<std::uint32_t>(k);
    l.beyond[k] = near ? 0.0 : 1.0;
    a += near ? 1 : 0;
  }
  pad_near(l, a);
}

// Each near point's 1/h, or with symmetric softening 1/h_ij for the target of squared h
// `target_h2`.
TIDESPH_VECTOR_CLONES
void near_softening(Lists& l, bool symmetric, double target_h2) {
  const std::size_t n = l.n_near;
  const std::uint32_t* __restrict near = l.near.data();
  const double* __restrict h2 = l.ph2.data();
  const double* __restrict own = l.pinv_h.data();
  double* __restrict inv_h = l.near_inv_h.data();
  if (symmetric) {
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) inv_h[k] = 1.0 / std::sqrt(0.5 * (h2[near[k]] + target_h2));
  } else {
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) inv_h[k] = own[near[k]];
  }
}

// Pull of the near points on a target at (x, y, z) (SPEC 3, softened_terms), with no
// potential from the target itself (slot `self`).
TIDESPH_VECTOR_CLONES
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
    const SoftenedTerms t = softened_terms(dx * dx + dy * dy + dz * dz, inv_h[k], m, bounds);
    ax[k] = t.force * dx;
    ay[k] = t.force * dy;
    az[k] = t.force * dz;
    if (want_potential) phi[k] = is_self ? 0.0 : -m * t.potential;
  }
  return summed(l, n, want_potential);
}

// Points beyond their clearance of a target at (x, y, z) (l.beyond, from split_points) act as point
// masses; the near ones contribute nothing here.
TIDESPH_VECTOR_CLONES
Pull beyond_terms(Lists& l, double x, double y, double z, bool want_potential) {
  const std::size_t n = l.n_points;
  const double* __restrict px = l.px.data();
  const double* __restrict py = l.py.data();
  const double* __restrict pz = l.pz.data();
  const double* __restrict pm = l.pm.data();
  const double* __restrict is_beyond = l.beyond.data();
  double* __restrict ax = l.ax.data();
  double* __restrict ay = l.ay.data();
  double* __restrict az = l.az.data();
  double* __restrict phi = l.phi.data();
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = px[k] - x, dy = py[k] - y, dz = pz[k] - z;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const bool beyond = is_beyond[k] != 0.0;
    // A near lane (the target itself at r = 0 among them) is computed and dropped.
    const SoftenedTerms t = newtonian_terms(r2, pm[k]);
    const double force = beyond ? t.force : 0.0;
    ax[k] = force * dx;
    ay[k] = force * dy;
    az[k] = force * dz;
    if (want_potential) phi[k] = beyond ? -pm[k] * t.potential : 0.0;
  }
  return summed(l, n, want_potential);
}

// Point masses: phi = -G m / r, a = G m d / r^3 (d = x_j - x): the bucket's far points.
TIDESPH_VECTOR_CLONES
Pull far_terms(Lists& l, double x, double y, double z, bool want_potential) {
  const std::size_t n = l.n_far;
  const double* __restrict fx = l.fx.data();
  const double* __restrict fy = l.fy.data();
  const double* __restrict fz = l.fz.data();
  const double* __restrict fm = l.fm.data();
  double* __restrict ax = l.ax.data();
  double* __restrict ay = l.ay.data();
  double* __restrict az = l.az.data();
  double* __restrict phi = l.phi.data();
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = fx[k] - x, dy = fy[k] - y, dz = fz[k] - z;
    const SoftenedTerms t = newtonian_terms(dx * dx + dy * dy + dz * dz, fm[k]);
    ax[k] = t.force * dx;
    ay[k] = t.force * dy;
    az[k] = t.force * dz;
    if (want_potential) phi[k] = -fm[k] * t.potential;
  }
  return summed(l, n, want_potential);
}

// Monopole and quadrupole of far cells: with d = com - x and r = -d,
//   phi = -G [M / r + (1/2) d.Q.d / r^5],  a = G [M d / r^3 - Q d / r^5 + (5/2) (d.Q.d) d / r^7].
TIDESPH_VECTOR_CLONES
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
    const double dx = cx[k] - x, dy = cy[k] - y, dz = cz[k] - z;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double inv_r = 1.0 / std::sqrt(r2);
    const double inv_r2 = inv_r * inv_r;
    const double inv_r3 = inv_r * inv_r2;
    const double inv_r5 = inv_r3 * inv_r2;
    const double qx = qxx[k] * dx + qxy[k] * dy + qxz[k] * dz;
    const double qy = qxy[k] * dx + qyy[k] * dy + qyz[k] * dz;
    const double qz = qxz[k] * dx + qyz[k] * dy + qzz[k] * dz;
    const double dqd = dx * qx + dy * qy + dz * qz;
    const double radial = cm[k] * inv_r3 + 2.5 * dqd * inv_r5 * inv_r2;
    ax[k] = radial * dx - qx * inv_r5;
    ay[k] = radial * dy - qy * inv_r5;
    az[k] = radial * dz - qz * inv_r5;
    if (want_potential) phi[k] = -(cm[k] * inv_r + 0.5 * dqd * inv_r5);
  }
  return summed(l, n, want_potential);
}

#ifdef TIDESPH_AVX512_PAIRS
// The loops below where the CPU has AVX-512, by hand (pair_avx512.hpp says why): the same
// terms, with 1/r from vrsqrt14pd and two Newton steps, and the sums kept in registers in
// lane_sum's order. They differ from the portable loops only by rounding: 1/r (and r), fused
// multiply-adds, and the order of some products; the split itself is the same.

// split_points and beyond_terms in one pass: the near points' indices packed into l.near, and
// the pull of the others (the target itself is near) as point masses returned.
__attribute__((target("avx512f"))) Pull split_and_beyond_avx512(Lists& l, double x, double y,
                                                                double z,
                                                                const Clearance& clearance,
                                                                bool want_potential) {
  const __m512d tx = _mm512_set1_pd(x), ty = _mm512_set1_pd(y), tz = _mm512_set1_pd(z);
  const __m512d half = _mm512_set1_pd(clearance.half), target = _mm512_set1_pd(clearance.target);
  __m512i index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i step = _mm512_set1_epi32(16);
  avx512::Sums s;
  std::size_t a = 0;
  for (std::size_t k = 0; k < l.n_points; k += 16) {  // n_points: a multiple of 16
    unsigned mask = 0;
    for (std::size_t half_block = 0; half_block < 2; ++half_block) {
      const std::size_t b = k + 8 * half_block;
      const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(l.px.data() + b), tx);
      const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(l.py.data() + b), ty);
      const __m512d dz = _mm512_sub_pd(_mm512_loadu_pd(l.pz.data() + b), tz);
      // Unfused, as split_points rounds it: the two paths make the same split.
      const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      const __m512d c2 = _mm512_fmadd_pd(half, _mm512_loadu_pd(l.pclear2.data() + b), target);
      const __mmask8 near = _mm512_cmp_pd_mask(r2, c2, _CMP_LE_OQ);
      const avx512::Terms t = avx512::newtonian(r2, _mm512_loadu_pd(l.pm.data() + b));
      avx512::add(s, static_cast<__mmask8>(~near), t.force, dx, dy, dz, t.phi);
      mask |= static_cast<unsigned>(near) << (8 * half_block);
    }
    _mm512_storeu_si512(l.near.data() + a,
                        _mm512_maskz_compress_epi32(static_cast<__mmask16>(mask), index));
    a += static_cast<std::size_t>(__builtin_popcount(mask));
    index = _mm512_add_epi32(index, step);
  }
  pad_near(l, a);
  const avx512::Totals t = avx512::totals(s);
  return {t.acceleration, want_potential ? t.potential : 0.0};
}

// near_terms: the near points by index, as softened pairs (1/h from near_softening).
__attribute__((target("avx512f"))) Pull near_terms_avx512(const Lists& l, double x, double y,
                                                          double z, std::uint32_t self,
                                                          bool want_potential) {
  const __m512d tx = _mm512_set1_pd(x), ty = _mm512_set1_pd(y), tz = _mm512_set1_pd(z);
  const __m512i self16 = _mm512_set1_epi32(static_cast<int>(self));
  const ArgumentBounds bounds;
  avx512::Sums s;
  for (std::size_t k = 0; k < l.n_near; k += 16) {  // n_near: a multiple of 16
    const __m512i j16 = _mm512_loadu_si512(l.near.data() + k);
    const __mmask16 is_self = _mm512_cmpeq_epi32_mask(
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, j16,
                                    reinterpret_cast<const int*>(l.pslot.data()), 4),
        self16);
    for (std::size_t half_block = 0; half_block < 2; ++half_block) {
      const __m256i j = half_block == 0 ? _mm512_maskz_extracti64x4_epi64(0xf, j16, 0)
                                        : _mm512_maskz_extracti64x4_epi64(0xf, j16, 1);
      const __m512d none = _mm512_setzero_pd();
      const __m512d px = _mm512_mask_i32gather_pd(none, 0xff, j, l.px.data(), 8);
      const __m512d py = _mm512_mask_i32gather_pd(none, 0xff, j, l.py.data(), 8);
      const __m512d pz = _mm512_mask_i32gather_pd(none, 0xff, j, l.pz.data(), 8);
      const __m512d pm = _mm512_mask_i32gather_pd(none, 0xff, j, l.pm.data(), 8);
      const __m512d dx = _mm512_sub_pd(px, tx), dy = _mm512_sub_pd(py, ty);
      const __m512d dz = _mm512_sub_pd(pz, tz);
      const __m512d r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
      const __m512d inv_h = _mm512_loadu_pd(l.near_inv_h.data() + k + 8 * half_block);
      const avx512::Terms t = avx512::softened(r2, inv_h, pm, bounds);
      // Every lane pulls (the target itself by 0: it sits at d = 0); the target's own lane
      // gives no potential.
      s.ax = _mm512_fmadd_pd(t.force, dx, s.ax);
      s.ay = _mm512_fmadd_pd(t.force, dy, s.ay);
      s.az = _mm512_fmadd_pd(t.force, dz, s.az);
      const auto own = static_cast<__mmask8>(is_self >> (8 * half_block));
      s.phi = _mm512_mask_sub_pd(s.phi, static_cast<__mmask8>(~own), s.phi, t.phi);
    }
  }
  const avx512::Totals t = avx512::totals(s);
  return {t.acceleration, want_potential ? t.potential : 0.0};
}

__attribute__((target("avx512f"))) Pull far_terms_avx512(const Lists& l, double x, double y,
                                                         double z, bool want_potential) {
  avx512::Sums s;
  const double target[3] = {x, y, z};
  // n_far: a multiple of 16
  avx512::add_point_masses(s, l.fx.data(), l.fy.data(), l.fz.data(), l.fm.data(), 0, l.n_far,
                           target);
  const avx512::Totals t = avx512::totals(s);
  return {t.acceleration, want_potential ? t.potential : 0.0};
}

// cell_terms' monopole and quadrupole.
__attribute__((target("avx512f"))) Pull cell_terms_avx512(const Lists& l, double x, double y,
                                                          double z, bool want_potential) {
  const __m512d tx = _mm512_set1_pd(x), ty = _mm512_set1_pd(y), tz = _mm512_set1_pd(z);
  const __m512d two_and_half = _mm512_set1_pd(2.5), one_half = _mm512_set1_pd(0.5);
  avx512::Sums s;
  for (std::size_t k = 0; k < l.n_cells; k += 8) {  // n_cells: a multiple of 16
    const auto [dx, dy, dz, r2] =
        avx512::offsets(l.cx.data(), l.cy.data(), l.cz.data(), k, tx, ty, tz);
    const __m512d inv_r = avx512::inverse_sqrt(r2);
    const __m512d inv_r2 = _mm512_mul_pd(inv_r, inv_r);
    const __m512d inv_r3 = _mm512_mul_pd(inv_r, inv_r2);
    const __m512d inv_r5 = _mm512_mul_pd(inv_r3, inv_r2);
    const __m512d xx = _mm512_loadu_pd(l.qxx.data() + k), yy = _mm512_loadu_pd(l.qyy.data() + k);
    const __m512d zz = _mm512_loadu_pd(l.qzz.data() + k), xy = _mm512_loadu_pd(l.qxy.data() + k);
    const __m512d xz = _mm512_loadu_pd(l.qxz.data() + k), yz = _mm512_loadu_pd(l.qyz.data() + k);
    const __m512d qx = _mm512_fmadd_pd(xz, dz, _mm512_fmadd_pd(xy, dy, _mm512_mul_pd(xx, dx)));
    const __m512d qy = _mm512_fmadd_pd(yz, dz, _mm512_fmadd_pd(yy, dy, _mm512_mul_pd(xy, dx)));
    const __m512d qz = _mm512_fmadd_pd(zz, dz, _mm512_fmadd_pd(yz, dy, _mm512_mul_pd(xz, dx)));
    const __m512d dqd = _mm512_fmadd_pd(dz, qz, _mm512_fmadd_pd(dy, qy, _mm512_mul_pd(dx, qx)));
    const __m512d m = _mm512_loadu_pd(l.cm.data() + k);
    const __m512d radial = _mm512_fmadd_pd(
        m, inv_r3, _mm512_mul_pd(_mm512_mul_pd(two_and_half, dqd), _mm512_mul_pd(inv_r5, inv_r2)));
    s.ax = _mm512_add_pd(s.ax, _mm512_fmsub_pd(radial, dx, _mm512_mul_pd(qx, inv_r5)));
    s.ay = _mm512_add_pd(s.ay, _mm512_fmsub_pd(radial, dy, _mm512_mul_pd(qy, inv_r5)));
    s.az = _mm512_add_pd(s.az, _mm512_fmsub_pd(radial, dz, _mm512_mul_pd(qz, inv_r5)));
    if (want_potential)
      s.phi = _mm512_sub_pd(
          s.phi, _mm512_fmadd_pd(m, inv_r, _mm512_mul_pd(_mm512_mul_pd(one_half, dqd), inv_r5)));
  }
  const avx512::Totals t = avx512::totals(s);
  return {t.acceleration, want_potential ? t.potential : 0.0};
}
#endif

#ifdef TIDESPH_AVX512_PAIRS
// The bucket's cells and far point masses in single precision, for the AVX-512 path (issue 6:
// they were a seventh of an evaluation at 10^5, in double). Coordinates are taken about the
// bucket's centre in units of L, the least distance from the targets' box to any of them, and
// masses in units of the largest, M: every scaled r is at least 1, so r^-7 neither overflows
// nor (with the range check in prepare_single_far) turns denormal (products with small masses
// may, which costs time only). The offsets are formed in single precision from coordinates of
// size up to H + r (H: the bucket's half-diagonal), so a term at r errs by ~2^-23 (1 + H / r)
// relative; buckets with H > 16 L fall back to double, which bounds that by ~2e-6 (measured
// ~2e-7 of the rms pull), against the tree's own ~1e-3. The sums run in 16 lanes and end in
// double.
struct SingleFar {
  std::vector<float> cx, cy, cz, cm, qxx, qyy, qzz, qxy, qxz, qyz;
  std::vector<float> fx, fy, fz, fm;
  std::size_t n_cells = 0, n_far = 0;  // multiples of 16
  double origin[3] = {0.0, 0.0, 0.0};
  double inv_length = 1.0, acceleration_scale = 1.0, potential_scale = 1.0;
};

// Scaled r spans at most this (r_max / r_min <= 1e4): r^-7 >= 1e-28 stays a normal float.
constexpr double single_far_range2 = 1e8;
// The bucket's half-diagonal is at most this many L (squared), which bounds each offset's
// rounding relative to r (above).
constexpr double single_far_size2 = 16.0 * 16.0;

// Over n points: the least squared distance from the box `targets`, the largest squared
// distance from `centre`, and the largest mass, folded into the three running values.
// (Vectorised: the per-bucket scan was 4 % of an evaluation as scalar code.)
__attribute__((target("avx512f"))) void scan_far(const double* x, const double* y, const double* z,
                                                 const double* m, std::size_t n,
                                                 const tree::Box& targets,
                                                 const double (&centre)[3], double& least2,
                                                 double& most2, double& most_mass) {
  const double lx = targets.lo[0], ly = targets.lo[1], lz = targets.lo[2];
  const double hx = targets.hi[0], hy = targets.hi[1], hz = targets.hi[2];
  double least = least2, most = most2, heaviest = most_mass;
#pragma omp simd reduction(min : least) reduction(max : most, heaviest)
  for (std::size_t k = 0; k < n; ++k) {
    const double gx = std::max({lx - x[k], 0.0, x[k] - hx});
    const double gy = std::max({ly - y[k], 0.0, y[k] - hy});
    const double gz = std::max({lz - z[k], 0.0, z[k] - hz});
    const double ex = x[k] - centre[0], ey = y[k] - centre[1], ez = z[k] - centre[2];
    least = std::min(least, gx * gx + gy * gy + gz * gz);
    most = std::max(most, ex * ex + ey * ey + ez * ez);
    heaviest = std::max(heaviest, m[k]);
  }
  least2 = least;
  most2 = most;
  most_mass = heaviest;
}

// (x - centre) / length for n values, in single precision.
__attribute__((target("avx512f"))) void scale_into(float* out, const double* x, std::size_t n,
                                                   double centre, double inv_length) {
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) out[k] = static_cast<float>((x[k] - centre) * inv_length);
}

// Fills f from the first n_cells cells and n_far far points of l; false where their distances
// from the targets span more than single_far_range2 allows (the double loops then run).
bool prepare_single_far(const Lists& l, std::size_t n_cells, std::size_t n_far,
                        const tree::Box& targets, SingleFar& f) {
  double centre[3], half_diagonal2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    centre[d] = 0.5 * (targets.lo[d] + targets.hi[d]);
    const double half = 0.5 * (targets.hi[d] - targets.lo[d]);
    half_diagonal2 += half * half;
  }
  double least2 = std::numeric_limits<double>::infinity(), most2 = 0.0, most_mass = 0.0;
  scan_far(l.cx.data(), l.cy.data(), l.cz.data(), l.cm.data(), n_cells, targets, centre, least2,
           most2, most_mass);
  scan_far(l.fx.data(), l.fy.data(), l.fz.data(), l.fm.data(), n_far, targets, centre, least2,
           most2, most_mass);
  const double reach = std::sqrt(most2) + std::sqrt(half_diagonal2);  // >= any target's r
  if (n_cells + n_far > 0 && !(least2 > 0.0 && reach * reach <= single_far_range2 * least2 &&
                               half_diagonal2 <= single_far_size2 * least2))
    return false;
  const double length = n_cells + n_far > 0 ? std::sqrt(least2) : 1.0;
  const double mass = most_mass > 0.0 ? most_mass : 1.0;
  std::copy(centre, centre + 3, f.origin);
  f.inv_length = 1.0 / length;
  f.acceleration_scale = mass / (length * length);
  f.potential_scale = mass / length;
  const double inv_mass = 1.0 / mass, inv_quadrupole = inv_mass * f.inv_length * f.inv_length;
  f.n_cells = (n_cells + 15) / 16 * 16;
  f.n_far = (n_far + 15) / 16 * 16;
  if (f.cx.size() < f.n_cells)
    Lists::grow(f.n_cells + f.n_cells / 2, f.cx, f.cy, f.cz, f.cm, f.qxx, f.qyy, f.qzz, f.qxy,
                f.qxz, f.qyz);
  if (f.fx.size() < f.n_far) Lists::grow(f.n_far + f.n_far / 2, f.fx, f.fy, f.fz, f.fm);
  scale_into(f.cx.data(), l.cx.data(), n_cells, centre[0], f.inv_length);
  scale_into(f.cy.data(), l.cy.data(), n_cells, centre[1], f.inv_length);
  scale_into(f.cz.data(), l.cz.data(), n_cells, centre[2], f.inv_length);
  scale_into(f.cm.data(), l.cm.data(), n_cells, 0.0, inv_mass);
  scale_into(f.qxx.data(), l.qxx.data(), n_cells, 0.0, inv_quadrupole);
  scale_into(f.qyy.data(), l.qyy.data(), n_cells, 0.0, inv_quadrupole);
  scale_into(f.qzz.data(), l.qzz.data(), n_cells, 0.0, inv_quadrupole);
  scale_into(f.qxy.data(), l.qxy.data(), n_cells, 0.0, inv_quadrupole);
  scale_into(f.qxz.data(), l.qxz.data(), n_cells, 0.0, inv_quadrupole);
  scale_into(f.qyz.data(), l.qyz.data(), n_cells, 0.0, inv_quadrupole);
  scale_into(f.fx.data(), l.fx.data(), n_far, centre[0], f.inv_length);
  scale_into(f.fy.data(), l.fy.data(), n_far, centre[1], f.inv_length);
  scale_into(f.fz.data(), l.fz.data(), n_far, centre[2], f.inv_length);
  scale_into(f.fm.data(), l.fm.data(), n_far, 0.0, inv_mass);
  // Massless pads at 3e4 L on each axis: beyond every target (all lie within 1e4 L of the
  // centre), so their terms are exactly zero, and no product among them leaves float's range.
  constexpr float pad_at = 3e4f;
  for (std::size_t k = n_cells; k < f.n_cells; ++k) {
    f.cx[k] = f.cy[k] = f.cz[k] = pad_at;
    f.cm[k] = f.qxx[k] = f.qyy[k] = f.qzz[k] = f.qxy[k] = f.qxz[k] = f.qyz[k] = 0.0f;
  }
  for (std::size_t k = n_far; k < f.n_far; ++k) {
    f.fx[k] = f.fy[k] = f.fz[k] = pad_at;
    f.fm[k] = 0.0f;
  }
  return true;
}

// 1/sqrt(x) to ~2^-23 for normal x > 0: vrsqrt14ps (2^-14) and one Newton step.
__attribute__((target("avx512f"))) inline __m512 inverse_sqrt_single(__m512 x) {
  const __m512 y = _mm512_maskz_rsqrt14_ps(0xffff, x);
  return _mm512_mul_ps(y, _mm512_fnmadd_ps(_mm512_mul_ps(x, _mm512_set1_ps(0.5f)),
                                           _mm512_mul_ps(y, y), _mm512_set1_ps(1.5f)));
}

// The 16 lanes summed in double, in a fixed order.
__attribute__((target("avx512f"))) inline double total_single(__m512 v) {
  // (masked forms: the unmasked ones warn in GCC 12, as pair_avx512.hpp says)
  const __m512d bits = _mm512_castps_pd(v);
  const __m512d low =
      _mm512_maskz_cvtps_pd(0xff, _mm256_castpd_ps(_mm512_maskz_extractf64x4_pd(0xf, bits, 0)));
  const __m512d high =
      _mm512_maskz_cvtps_pd(0xff, _mm256_castpd_ps(_mm512_maskz_extractf64x4_pd(0xf, bits, 1)));
  return avx512::total(_mm512_add_pd(low, high));
}

// cell_terms and far_terms together, from f, for a target at (x, y, z).
__attribute__((target("avx512f"))) Pull single_far_terms_avx512(const SingleFar& f, double x,
                                                                double y, double z,
                                                                bool want_potential) {
  const __m512 tx = _mm512_set1_ps(static_cast<float>((x - f.origin[0]) * f.inv_length));
  const __m512 ty = _mm512_set1_ps(static_cast<float>((y - f.origin[1]) * f.inv_length));
  const __m512 tz = _mm512_set1_ps(static_cast<float>((z - f.origin[2]) * f.inv_length));
  const __m512 two_and_half = _mm512_set1_ps(2.5f), one_half = _mm512_set1_ps(0.5f);
  __m512 ax = _mm512_setzero_ps(), ay = _mm512_setzero_ps(), az = _mm512_setzero_ps();
  __m512 phi = _mm512_setzero_ps();
  for (std::size_t k = 0; k < f.n_cells; k += 16) {
    const __m512 dx = _mm512_sub_ps(_mm512_loadu_ps(f.cx.data() + k), tx);
    const __m512 dy = _mm512_sub_ps(_mm512_loadu_ps(f.cy.data() + k), ty);
    const __m512 dz = _mm512_sub_ps(_mm512_loadu_ps(f.cz.data() + k), tz);
    const __m512 r2 = _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
    const __m512 inv_r = inverse_sqrt_single(r2);
    const __m512 inv_r2 = _mm512_mul_ps(inv_r, inv_r);
    const __m512 inv_r3 = _mm512_mul_ps(inv_r, inv_r2);
    const __m512 inv_r5 = _mm512_mul_ps(inv_r3, inv_r2);
    const __m512 xx = _mm512_loadu_ps(f.qxx.data() + k), yy = _mm512_loadu_ps(f.qyy.data() + k);
    const __m512 zz = _mm512_loadu_ps(f.qzz.data() + k), xy = _mm512_loadu_ps(f.qxy.data() + k);
    const __m512 xz = _mm512_loadu_ps(f.qxz.data() + k), yz = _mm512_loadu_ps(f.qyz.data() + k);
    const __m512 qx = _mm512_fmadd_ps(xz, dz, _mm512_fmadd_ps(xy, dy, _mm512_mul_ps(xx, dx)));
    const __m512 qy = _mm512_fmadd_ps(yz, dz, _mm512_fmadd_ps(yy, dy, _mm512_mul_ps(xy, dx)));
    const __m512 qz = _mm512_fmadd_ps(zz, dz, _mm512_fmadd_ps(yz, dy, _mm512_mul_ps(xz, dx)));
    const __m512 dqd = _mm512_fmadd_ps(dz, qz, _mm512_fmadd_ps(dy, qy, _mm512_mul_ps(dx, qx)));
    const __m512 m = _mm512_loadu_ps(f.cm.data() + k);
    const __m512 radial = _mm512_fmadd_ps(
        m, inv_r3, _mm512_mul_ps(_mm512_mul_ps(two_and_half, dqd), _mm512_mul_ps(inv_r5, inv_r2)));
    ax = _mm512_add_ps(ax, _mm512_fmsub_ps(radial, dx, _mm512_mul_ps(qx, inv_r5)));
    ay = _mm512_add_ps(ay, _mm512_fmsub_ps(radial, dy, _mm512_mul_ps(qy, inv_r5)));
    az = _mm512_add_ps(az, _mm512_fmsub_ps(radial, dz, _mm512_mul_ps(qz, inv_r5)));
    if (want_potential)
      phi = _mm512_sub_ps(
          phi, _mm512_fmadd_ps(m, inv_r, _mm512_mul_ps(_mm512_mul_ps(one_half, dqd), inv_r5)));
  }
  for (std::size_t k = 0; k < f.n_far; k += 16) {
    const __m512 dx = _mm512_sub_ps(_mm512_loadu_ps(f.fx.data() + k), tx);
    const __m512 dy = _mm512_sub_ps(_mm512_loadu_ps(f.fy.data() + k), ty);
    const __m512 dz = _mm512_sub_ps(_mm512_loadu_ps(f.fz.data() + k), tz);
    const __m512 r2 = _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
    const __m512 inv_r = inverse_sqrt_single(r2);
    const __m512 m_inv_r = _mm512_mul_ps(_mm512_loadu_ps(f.fm.data() + k), inv_r);
    const __m512 force = _mm512_mul_ps(_mm512_mul_ps(m_inv_r, inv_r), inv_r);
    ax = _mm512_fmadd_ps(force, dx, ax);
    ay = _mm512_fmadd_ps(force, dy, ay);
    az = _mm512_fmadd_ps(force, dz, az);
    if (want_potential) phi = _mm512_sub_ps(phi, m_inv_r);
  }
  const Vec3 acceleration(total_single(ax), total_single(ay), total_single(az));
  return {f.acceleration_scale * acceleration,
          want_potential ? f.potential_scale * total_single(phi) : 0.0};
}
#endif

// The distance from a target inside which a cell must be opened: l / theta + delta, with l the
// longest side of the cell's box and delta the offset of its centre of mass from the box's
// centre (Barnes & Hut 1989; GADGET-2's form), so an off-centre mass is opened sooner.
double opening_distance(const tree::Box& box, const double (&com)[3], double opening_angle) {
  double side = 0.0, offset2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    side = std::max(side, box.hi[d] - box.lo[d]);
    const double off = com[d] - 0.5 * (box.lo[d] + box.hi[d]);
    offset2 += off * off;
  }
  return side / opening_angle + std::sqrt(offset2);
}

}  // namespace walk_kernels

using namespace walk_kernels;

GravityTree::GravityTree(std::span<const ParticleId> id, std::span<const Vec3> position,
                         std::span<const double> mass, std::span<const double> smoothing_length,
                         std::span<const PointRecord> remote_points,
                         std::span<const MultipoleRecord> remote_multipoles, const tree::Cube& cube,
                         const TreeSettings& settings)
    : settings_(settings),
      n_local_(position.size()),
      n_points_(position.size() + remote_points.size()) {
  // Items: local points, remote points, remote multipoles (placed at their centres of mass).
  const std::size_t n_items = n_points_ + remote_multipoles.size();
  std::vector<Vec3> where(n_items);
  std::vector<double> reach(n_items), item_mass(n_items);
  std::vector<ParticleId> key_id(n_items);
  for (std::size_t i = 0; i < n_local_; ++i) {
    where[i] = position[i];
    reach[i] = smoothing_length[i];
    item_mass[i] = mass[i];
    key_id[i] = id[i];
  }
  for (std::size_t k = 0; k < remote_points.size(); ++k) {
    const PointRecord& r = remote_points[k];
    const std::size_t i = n_local_ + k;
    where[i] = Vec3(r.position[0], r.position[1], r.position[2]);
    reach[i] = r.smoothing_length;
    item_mass[i] = r.mass;
    key_id[i] = r.id;
  }
  multipoles_.resize(remote_multipoles.size());
  for (std::size_t k = 0; k < remote_multipoles.size(); ++k) {
    const MultipoleRecord& r = remote_multipoles[k];
    Moments& m = multipoles_[k];
    std::copy(r.com, r.com + 3, m.com);
    std::copy(r.quadrupole, r.quadrupole + 6, m.quadrupole);
    m.mass = r.mass;
    std::copy(r.lo, r.lo + 3, m.box.lo);
    std::copy(r.hi, r.hi + 3, m.box.hi);
    m.h_max = r.h_max;
    const std::size_t i = n_points_ + k;
    where[i] = Vec3(r.com[0], r.com[1], r.com[2]);
    reach[i] = r.h_max;
    item_mass[i] = r.mass;
    key_id[i] = std::numeric_limits<ParticleId>::max() - k;  // after any particle at that key
  }
  octree_ = tree::Octree(where, reach, key_id, cube, settings.leaf_size);
  const auto& order = octree_.order();
  slot_mass_.resize(n_items);
  slot_id_.resize(n_items);
  for (std::size_t s = 0; s < n_items; ++s) {
    slot_mass_[s] = item_mass[order[s]];
    slot_id_[s] = key_id[order[s]];
  }

  // Moments, children before parents: mass and centre first, then the quadrupole about it by
  // the parallel-axis theorem, Q = sum_k [Q_k + m_k (3 d d^T - |d|^2 I)], d = c_k - com.
  const auto& tree_nodes = octree_.nodes();
  nodes_.resize(tree_nodes.size());
  std::vector<const Moments*> parts;
  Moments point{};
  std::vector<Moments> leaf_points;
  for (std::size_t k = tree_nodes.size(); k-- > 0;) {
    const tree::Node& node = tree_nodes[k];
    leaf_points.clear();
    parts.clear();
    if (node.leaf()) {
      leaf_points.reserve(node.count());
      for (std::uint32_t s = node.begin; s < node.end; ++s) {
        const std::uint32_t item = order[s];
        if (item >= n_points_) {
          leaf_points.push_back(multipoles_[item - n_points_]);
          continue;
        }
        point = Moments{};
        point.com[0] = octree_.x[s];
        point.com[1] = octree_.y[s];
        point.com[2] = octree_.z[s];
        point.mass = slot_mass_[s];
        point.box.add(point.com[0], point.com[1], point.com[2]);
        point.h_max = octree_.h[s];
        leaf_points.push_back(point);
      }
      for (const Moments& m : leaf_points) parts.push_back(&m);
    } else {
      for (int c = 0; c < node.n_children; ++c)
        parts.push_back(&nodes_[static_cast<std::size_t>(node.first_child + c)]);
    }
    Moments& out = nodes_[k];
    out = Moments{};
    double weighted[3] = {0, 0, 0};
    for (const Moments* p : parts) {
      out.mass += p->mass;
      for (int d = 0; d < 3; ++d) weighted[d] += p->mass * p->com[d];
      out.box.add(p->box);
      out.h_max = std::max(out.h_max, p->h_max);
    }
    for (int d = 0; d < 3; ++d) out.com[d] = weighted[d] / out.mass;
    for (const Moments* p : parts) {
      const double d[3] = {p->com[0] - out.com[0], p->com[1] - out.com[1], p->com[2] - out.com[2]};
      const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      out.quadrupole[0] += p->quadrupole[0] + p->mass * (3.0 * d[0] * d[0] - d2);
      out.quadrupole[1] += p->quadrupole[1] + p->mass * (3.0 * d[1] * d[1] - d2);
      out.quadrupole[2] += p->quadrupole[2] + p->mass * (3.0 * d[2] * d[2] - d2);
      out.quadrupole[3] += p->quadrupole[3] + p->mass * 3.0 * d[0] * d[1];
      out.quadrupole[4] += p->quadrupole[4] + p->mass * 3.0 * d[0] * d[2];
      out.quadrupole[5] += p->quadrupole[5] + p->mass * 3.0 * d[1] * d[2];
    }
  }
  opening_.resize(nodes_.size());
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Moments& m = nodes_[k];
    Opening& o = opening_[k];
    std::copy(m.com, m.com + 3, o.com);
    const double open_within = opening_distance(m.box, m.com, settings.opening_angle);
    o.open2 = open_within * open_within;
    o.box = m.box;
    const double clear = settings.softening_clearance * m.h_max;
    o.clear2 = clear * clear;
  }
  OpeningLanes& w = lanes_;
  for (auto* v : {&w.cx, &w.cy, &w.cz, &w.open2, &w.lox, &w.loy, &w.loz, &w.hix, &w.hiy, &w.hiz,
                  &w.clear2, &w.mass, &w.qxx, &w.qyy, &w.qzz, &w.qxy, &w.qxz, &w.qyz})
    v->resize(nodes_.size());
  points_only_.assign(nodes_.size(), 1);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Opening& o = opening_[k];
    w.cx[k] = o.com[0];
    w.cy[k] = o.com[1];
    w.cz[k] = o.com[2];
    w.open2[k] = o.open2;
    w.lox[k] = o.box.lo[0];
    w.loy[k] = o.box.lo[1];
    w.loz[k] = o.box.lo[2];
    w.hix[k] = o.box.hi[0];
    w.hiy[k] = o.box.hi[1];
    w.hiz[k] = o.box.hi[2];
    w.clear2[k] = o.clear2;
    const Moments& m = nodes_[k];
    w.mass[k] = m.mass;
    w.qxx[k] = m.quadrupole[0];
    w.qyy[k] = m.quadrupole[1];
    w.qzz[k] = m.quadrupole[2];
    w.qxy[k] = m.quadrupole[3];
    w.qxz[k] = m.quadrupole[4];
    w.qyz[k] = m.quadrupole[5];
    const tree::Node& node = tree_nodes[k];
    if (node.leaf())
      for (std::uint32_t s = node.begin; s < node.end; ++s)
        if (order[s] >= n_points_) points_only_[k] = 0;
  }
  slot_inv_h_.resize(n_items);
  slot_h2_.resize(n_items);
  slot_clear2_.resize(n_items);
  for (std::size_t s = 0; s < n_items; ++s) {
    const double h = octree_.h[s], clear = settings.softening_clearance * h;
    slot_inv_h_[s] = 1.0 / h;
    slot_h2_[s] = h * h;
    slot_clear2_[s] = clear * clear;
  }
}

double GravityTree::clearance2(double source_clear2, double target_clear2) const {
  return settings_.symmetric_softening ? 0.5 * (source_clear2 + target_clear2) : source_clear2;
}

bool GravityTree::accepts(const Opening& cell, const tree::Box& targets,
                          double target_clear2) const {
  if (tree::distance_squared(targets, cell.com) <= cell.open2) return false;
  return tree::distance_squared(targets, cell.box) > clearance2(cell.clear2, target_clear2);
}

void GravityTree::add_forces(double gravitational_constant, std::span<Vec3> acceleration,
                             std::span<double> potential, std::span<double> interactions,
                             std::span<const std::uint8_t> active) const {
  const auto& tree_nodes = octree_.nodes();
  if (tree_nodes.empty()) return;
  const auto& order = octree_.order();
  const auto is_target = [&](std::uint32_t i) {
    return i < n_local_ && (active.empty() || active[i]);
  };
  const bool want_potential = !potential.empty();
#ifdef TIDESPH_AVX512_PAIRS
  const bool hand_vectorised = avx512::available() && !settings_.portable_kernels;
#else
  const bool hand_vectorised = false;
#endif
  Lists l;
#ifdef TIDESPH_AVX512_PAIRS
  SingleFar far_single;
#endif
  std::vector<std::int32_t> stack;
  // Targets that share one walk and one set of lists. Larger buckets walk less and pay more
  // per target (their lists are longer): at 10^5 (force bench, one core, AMD EPYC with
  // AVX-512) 16 / 32 / 48 / 64 / 80 / 96 / 128 gave 6.9 / 6.1 / 5.5 / 5.45 / 5.3 / 5.4 / 5.4 us,
  // flat from 64 on, where the interactions grow (2529 a particle at 64, 2309 at 32).
  constexpr std::uint32_t bucket_size = 64;
  for (const tree::SlotRange& bucket : tree::target_groups(octree_, bucket_size)) {
    tree::Box targets;
    double h_targets = 0.0;
    for (std::uint32_t s = bucket.begin; s < bucket.end; ++s)
      if (is_target(order[s])) {
        targets.add(octree_.x[s], octree_.y[s], octree_.z[s]);
        h_targets = std::max(h_targets, octree_.h[s]);
      }
    if (targets.empty()) continue;
    const double clear_targets = settings_.softening_clearance * h_targets;
    const double target_clear2 = clear_targets * clear_targets;

    l.clear();
    if (hand_vectorised)
      walk_avx512(targets, target_clear2, l, stack);
    else
      walk(targets, target_clear2, l, stack);
    const std::size_t real_points = l.n_points + l.n_far, real_cells = l.n_cells;
#ifdef TIDESPH_AVX512_PAIRS
    const bool single_far = hand_vectorised && settings_.single_precision_far_field &&
                            prepare_single_far(l, l.n_cells, l.n_far, targets, far_single);
#endif
    l.fit_results();

    for (std::uint32_t s = bucket.begin; s < bucket.end; ++s) {
      const std::uint32_t i = order[s];
      if (!is_target(i)) continue;
      const double x = octree_.x[s], y = octree_.y[s], z = octree_.z[s];
      const double h2 = octree_.h[s] * octree_.h[s];
      const double clear = settings_.softening_clearance * octree_.h[s];
      const bool symmetric = settings_.symmetric_softening;
      const Clearance clearance(symmetric, clear * clear);
      Pull near, beyond, far, cells;
      if (hand_vectorised) {
#ifdef TIDESPH_AVX512_PAIRS
        beyond = split_and_beyond_avx512(l, x, y, z, clearance, want_potential);
        near_softening(l, symmetric, h2);
        near = near_terms_avx512(l, x, y, z, s, want_potential);
        if (single_far) {
          far = single_far_terms_avx512(far_single, x, y, z, want_potential);
          cells = {Vec3::Zero(), 0.0};
        } else {
          far = far_terms_avx512(l, x, y, z, want_potential);
          cells = cell_terms_avx512(l, x, y, z, want_potential);
        }
#endif
      } else {
        split_points(l, x, y, z, clearance);
        near_softening(l, symmetric, h2);
        near = near_terms(l, x, y, z, s, want_potential);
        beyond = beyond_terms(l, x, y, z, want_potential);
        far = far_terms(l, x, y, z, want_potential);
        cells = cell_terms(l, x, y, z, want_potential);
      }
      acceleration[i] += gravitational_constant * (near.acceleration + beyond.acceleration +
                                                   far.acceleration + cells.acceleration);
      if (want_potential)
        potential[i] = gravitational_constant *
                       (near.potential + beyond.potential + far.potential + cells.potential);
      interactions[i] += static_cast<double>(real_points + real_cells);
    }
  }
}

void GravityTree::walk(const tree::Box& targets, double target_clear2, Lists& l,
                       std::vector<std::int32_t>& stack) const {
  const auto& tree_nodes = octree_.nodes();
  stack.assign(1, 0);
  while (!stack.empty()) {
    const auto k = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    const tree::Node& node = tree_nodes[k];
    if (accepts(opening_[k], targets, target_clear2)) {
      const Moments& cell = nodes_[k];
      l.add_cell(cell.com, cell.mass, cell.quadrupole);
    } else if (node.leaf()) {
      add_leaf_items(node, targets, target_clear2, l);
    } else {
      for (int c = node.n_children - 1; c >= 0; --c) stack.push_back(node.first_child + c);
    }
  }
}

void GravityTree::add_leaf_items(const tree::Node& leaf, const tree::Box& targets,
                                 double target_clear2, Lists& l) const {
  const auto& order = octree_.order();
  for (std::uint32_t s = leaf.begin; s < leaf.end; ++s) {
    const std::uint32_t item = order[s];
    if (item < n_points_) {
      // A point beyond the clearance of every target acts as a point mass, by the test that
      // accepts cells (a cell of one point): its pull is the monopole's, without the erf and
      // exp that the near points cost.
      const double position[3] = {octree_.x[s], octree_.y[s], octree_.z[s]};
      if (tree::distance_squared(targets, position) > clearance2(slot_clear2_[s], target_clear2))
        l.add_far(position, slot_mass_[s]);
      else
        l.add_point(position[0], position[1], position[2], slot_mass_[s], slot_inv_h_[s],
                    slot_h2_[s], slot_clear2_[s], s);
    } else {  // a remote cell: accepted for all of this rank's domain when it was sent
      const Moments& m = multipoles_[item - n_points_];
      l.add_cell(m.com, m.mass, m.quadrupole);
    }
  }
}

#ifdef TIDESPH_AVX512_PAIRS
namespace walk_kernels {

// The bucket's box and clearance, broadcast for the vector tests below. (Intrinsics only in
// functions of their own: a lambda does not inherit the target attribute.)
struct TargetLanes {
  __m512d lox, loy, loz, hix, hiy, hiz, half, clear2;
  bool symmetric;
};

__attribute__((target("avx512f"))) inline __m512d gap_lanes(__m512d below, __m512d above) {
  return _mm512_maskz_max_pd(0xff, _mm512_maskz_max_pd(0xff, below, above), _mm512_setzero_pd());
}

// Squared distance from the targets' box to the boxes [lo, hi] of 8 lanes: tree::distance_squared
// lane by lane (the same differences, the larger gap, 0 inside, unfused sums in x, y, z order).
__attribute__((target("avx512f"))) inline __m512d box_gap2(const TargetLanes& t, __m512d lox,
                                                           __m512d loy, __m512d loz, __m512d hix,
                                                           __m512d hiy, __m512d hiz) {
  const __m512d gx = gap_lanes(_mm512_sub_pd(t.lox, hix), _mm512_sub_pd(lox, t.hix));
  const __m512d gy = gap_lanes(_mm512_sub_pd(t.loy, hiy), _mm512_sub_pd(loy, t.hiy));
  const __m512d gz = gap_lanes(_mm512_sub_pd(t.loz, hiz), _mm512_sub_pd(loz, t.hiz));
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(gx, gx), _mm512_mul_pd(gy, gy)),
                       _mm512_mul_pd(gz, gz));
}

// GravityTree::clearance2, lane by lane.
__attribute__((target("avx512f"))) inline __m512d clearance2_lanes(const TargetLanes& t,
                                                                   __m512d source) {
  return t.symmetric ? _mm512_mul_pd(t.half, _mm512_add_pd(source, t.clear2)) : source;
}

__attribute__((target("avx512f"))) inline __m512d load_lanes(const std::vector<double>& v,
                                                             std::size_t at, __mmask8 lanes) {
  return _mm512_maskz_loadu_pd(lanes, v.data() + at);
}

// The lanes of `keep` stored in order at out[at...] (compressed in a register, stored whole:
// the arrays have room for 8 past `at`).
__attribute__((target("avx512f"))) inline void pack_lanes(std::vector<double>& out, std::size_t at,
                                                          __mmask8 keep, __m512d v) {
  _mm512_storeu_pd(out.data() + at, _mm512_maskz_compress_pd(keep, v));
}

}  // namespace walk_kernels

__attribute__((target("avx512f"))) void GravityTree::walk_avx512(
    const tree::Box& targets, double target_clear2, Lists& l,
    std::vector<std::int32_t>& stack) const {
  const auto& tree_nodes = octree_.nodes();
  if (tree_nodes[0].leaf() || accepts(opening_[0], targets, target_clear2)) {
    walk(targets, target_clear2, l, stack);  // a tree of one leaf, or a far bucket
    return;
  }
  const TargetLanes t{
      _mm512_set1_pd(targets.lo[0]), _mm512_set1_pd(targets.lo[1]), _mm512_set1_pd(targets.lo[2]),
      _mm512_set1_pd(targets.hi[0]), _mm512_set1_pd(targets.hi[1]), _mm512_set1_pd(targets.hi[2]),
      _mm512_set1_pd(0.5),           _mm512_set1_pd(target_clear2), settings_.symmetric_softening};
  const OpeningLanes& w = lanes_;
  stack.assign(1, 0);
  while (!stack.empty()) {
    const tree::Node& node = tree_nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    const auto first = static_cast<std::size_t>(node.first_child);
    const auto lanes = static_cast<__mmask8>((1u << node.n_children) - 1);
    // accepts() for the children: d(com) > open distance, and d(box) > clearance.
    const __m512d cx = load_lanes(w.cx, first, lanes), cy = load_lanes(w.cy, first, lanes);
    const __m512d cz = load_lanes(w.cz, first, lanes);
    const __mmask8 open_ok = _mm512_cmp_pd_mask(box_gap2(t, cx, cy, cz, cx, cy, cz),
                                                load_lanes(w.open2, first, lanes), _CMP_GT_OQ);
    const __mmask8 clear_ok = _mm512_cmp_pd_mask(
        box_gap2(t, load_lanes(w.lox, first, lanes), load_lanes(w.loy, first, lanes),
                 load_lanes(w.loz, first, lanes), load_lanes(w.hix, first, lanes),
                 load_lanes(w.hiy, first, lanes), load_lanes(w.hiz, first, lanes)),
        clearance2_lanes(t, load_lanes(w.clear2, first, lanes)), _CMP_GT_OQ);
    const auto accepted = static_cast<__mmask8>(open_ok & clear_ok & lanes);
    const auto opened = static_cast<unsigned>(lanes) & ~static_cast<unsigned>(accepted);
    if (accepted != 0) {  // their moments packed from the structures of arrays, in order
      l.reserve_cells(8);
      const std::size_t at = l.n_cells;
      pack_lanes(l.cx, at, accepted, cx);
      pack_lanes(l.cy, at, accepted, cy);
      pack_lanes(l.cz, at, accepted, cz);
      pack_lanes(l.cm, at, accepted, load_lanes(w.mass, first, lanes));
      pack_lanes(l.qxx, at, accepted, load_lanes(w.qxx, first, lanes));
      pack_lanes(l.qyy, at, accepted, load_lanes(w.qyy, first, lanes));
      pack_lanes(l.qzz, at, accepted, load_lanes(w.qzz, first, lanes));
      pack_lanes(l.qxy, at, accepted, load_lanes(w.qxy, first, lanes));
      pack_lanes(l.qxz, at, accepted, load_lanes(w.qxz, first, lanes));
      pack_lanes(l.qyz, at, accepted, load_lanes(w.qyz, first, lanes));
      l.n_cells += static_cast<std::size_t>(__builtin_popcount(accepted));
    }
    for (unsigned bits = opened; bits != 0; bits &= bits - 1) {
      const std::size_t child = first + static_cast<std::size_t>(__builtin_ctz(bits));
      const tree::Node& leaf = tree_nodes[child];
      if (!leaf.leaf()) continue;
      if (!points_only_[child]) {  // remote multipoles among them: item by item, as walk()
        add_leaf_items(leaf, targets, target_clear2, l);
        continue;
      }
      // The leaf's points 8 at a time: far ones (beyond their clearance of every target)
      // packed into the point masses, the others into the near points, in slot order.
      for (std::uint32_t s = leaf.begin; s < leaf.end; s += 8) {
        const std::uint32_t count = std::min<std::uint32_t>(8, leaf.end - s);
        const auto in = static_cast<__mmask8>((1u << count) - 1);
        l.reserve_points(8);
        const __m512d x = load_lanes(octree_.x, s, in), y = load_lanes(octree_.y, s, in);
        const __m512d z = load_lanes(octree_.z, s, in), m = load_lanes(slot_mass_, s, in);
        const __m512d c2 = load_lanes(slot_clear2_, s, in);
        const auto far = static_cast<__mmask8>(
            _mm512_cmp_pd_mask(box_gap2(t, x, y, z, x, y, z), clearance2_lanes(t, c2), _CMP_GT_OQ) &
            in);
        const auto near = static_cast<__mmask8>(in & ~far);
        pack_lanes(l.fx, l.n_far, far, x);
        pack_lanes(l.fy, l.n_far, far, y);
        pack_lanes(l.fz, l.n_far, far, z);
        pack_lanes(l.fm, l.n_far, far, m);
        l.n_far += static_cast<std::size_t>(__builtin_popcount(far));
        pack_lanes(l.px, l.n_points, near, x);
        pack_lanes(l.py, l.n_points, near, y);
        pack_lanes(l.pz, l.n_points, near, z);
        pack_lanes(l.pm, l.n_points, near, m);
        pack_lanes(l.pinv_h, l.n_points, near, load_lanes(slot_inv_h_, s, in));
        pack_lanes(l.ph2, l.n_points, near, load_lanes(slot_h2_, s, in));
        pack_lanes(l.pclear2, l.n_points, near, c2);
        for (std::uint32_t lane = 0; lane < count; ++lane)  // the near ones' slots, in order
          if ((near >> lane & 1u) != 0) l.pslot[l.n_points++] = s + lane;
      }
    }
    for (int c = node.n_children - 1; c >= 0; --c)
      if ((opened >> c & 1u) != 0 && !tree_nodes[first + static_cast<std::size_t>(c)].leaf())
        stack.push_back(static_cast<std::int32_t>(first) + c);
  }
}
#endif

void GravityTree::export_essentials(const TargetRegion& region, std::vector<PointRecord>& points,
                                    std::vector<MultipoleRecord>& multipoles) const {
  points.clear();
  multipoles.clear();
  const auto& tree_nodes = octree_.nodes();
  if (tree_nodes.empty() || region.boxes.empty()) return;
  const auto acceptable = [&](const Opening& cell) {
    const double clear_targets = settings_.softening_clearance * region.h_max;
    const double target_clear2 = clear_targets * clear_targets;
    if (accepts(cell, region.extent, target_clear2)) return true;
    return std::all_of(region.boxes.begin(), region.boxes.end(),
                       [&](const tree::Box& b) { return accepts(cell, b, target_clear2); });
  };
  const auto send_point = [&](std::uint32_t s) {
    PointRecord r{};
    r.id = slot_id_[s];
    r.position[0] = octree_.x[s];
    r.position[1] = octree_.y[s];
    r.position[2] = octree_.z[s];
    r.mass = slot_mass_[s];
    r.smoothing_length = octree_.h[s];
    points.push_back(r);
  };
  std::vector<std::int32_t> stack{0};
  while (!stack.empty()) {
    const auto k = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    const Moments& cell = nodes_[k];
    const tree::Node& node = tree_nodes[k];
    if (node.count() > 1 && acceptable(opening_[k])) {
      MultipoleRecord r{};
      std::copy(cell.com, cell.com + 3, r.com);
      r.mass = cell.mass;
      std::copy(cell.quadrupole, cell.quadrupole + 6, r.quadrupole);
      std::copy(cell.box.lo, cell.box.lo + 3, r.lo);
      std::copy(cell.box.hi, cell.box.hi + 3, r.hi);
      r.h_max = cell.h_max;
      multipoles.push_back(r);
    } else if (node.leaf()) {
      for (std::uint32_t s = node.begin; s < node.end; ++s) send_point(s);
    } else {
      for (int c = node.n_children - 1; c >= 0; --c) stack.push_back(node.first_child + c);
    }
  }
}

}  // namespace tidesph::gravity
