#pragma once
// The gravity tree walk's kernels: the interaction lists of one bucket of targets and the
// sums over them (near points with their Gaussian softening, far points, cells with their
// quadrupoles), portable and AVX-512, and the AVX-512 walk's lane tests. Included by
// tree_walk.cpp alone, so that the walk and its kernels stay one translation unit (the
// compiler inlines and vectorises them together).

#include <algorithm>
#include <cmath>
#include <limits>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/gravity/tree.hpp"

#include "../core/clones.hpp"
#include "pair_lanes.hpp"

namespace tidesph::gravity {

// Named, not anonymous: the clones of its loops (core/clones.hpp) have external linkage, and so
// must the types they take.
namespace walk_kernels {

using namespace portable_lanes;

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
// cloned (baseline code has no fused multiply-add), so r^2 is rounded unfused, as the AVX-512
// form rounds it.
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

// The sums over the lists, once per clone: near_softening, near_terms, beyond_terms, far_terms
// and cell_terms (tree_loops.hpp).
#define TIDESPH_CLONED_LOOPS "../gravity/tree_loops.hpp"
#include "../core/clone_regions.inc"

#ifdef TIDESPH_AVX512_PAIRS
// The loops below where the CPU has AVX-512, by hand (pair_lanes.hpp says why): the same
// terms, with 1/r from vrsqrt14pd and two Newton steps, and the sums kept in registers in
// lane_sum's order. They differ from the portable loops only by rounding: 1/r (and r), fused
// multiply-adds, and the order of some products; the split itself is the same.

// v at the 8 indices j (a function, not a lambda: a lambda does not inherit the target
// attribute).
__attribute__((target("avx512f"))) inline lanes::F64x8 gather(const std::vector<double>& v,
                                                              __m256i j) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, j, v.data(), 8);
}

// split_points and beyond_terms in one pass: the near points' indices packed into l.near, and
// the pull of the others (the target itself is near) as point masses returned.
__attribute__((target("avx512f"))) Pull split_and_beyond_avx512(Lists& l, double x, double y,
                                                                double z,
                                                                const Clearance& clearance,
                                                                bool want_potential) {
  using lanes::F64x8;
  const F64x8 tx(x), ty(y), tz(z), half(clearance.half), target(clearance.target);
  __m512i index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i step = _mm512_set1_epi32(16);
  avx512::Sums s;
  std::size_t a = 0;
  for (std::size_t k = 0; k < l.n_points; k += 16) {  // n_points: a multiple of 16
    unsigned mask = 0;
    for (std::size_t half_block = 0; half_block < 2; ++half_block) {
      const std::size_t b = k + 8 * half_block;
      const F64x8 dx = F64x8::load(l.px.data() + b) - tx, dy = F64x8::load(l.py.data() + b) - ty;
      const F64x8 dz = F64x8::load(l.pz.data() + b) - tz;
      // Unfused, as split_points rounds it: the two paths make the same split.
      const F64x8 r2 = dx * dx + dy * dy + dz * dz;
      const F64x8 c2 = mul_add(half, F64x8::load(l.pclear2.data() + b), target);
      const __mmask8 near = (r2 <= c2).bits;
      const avx512::PairTerms<F64x8> t = avx512::point_mass_terms(r2, F64x8::load(l.pm.data() + b));
      avx512::add(s, static_cast<__mmask8>(~near), t.force, dx, dy, dz, t.depth);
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
  using lanes::F64x8;
  const F64x8 tx(x), ty(y), tz(z);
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
      const F64x8 dx = gather(l.px, j) - tx, dy = gather(l.py, j) - ty, dz = gather(l.pz, j) - tz;
      const F64x8 inv_h = F64x8::load(l.near_inv_h.data() + k + 8 * half_block);
      const avx512::PairTerms<F64x8> t = avx512::softened_cloud_terms(
          dot3(dx, dy, dz, dx, dy, dz), inv_h, gather(l.pm, j), bounds);
      // Every lane pulls (the target itself by 0: it sits at d = 0); the target's own lane
      // gives no potential.
      s.ax = mul_add(t.force, dx, s.ax).v;
      s.ay = mul_add(t.force, dy, s.ay).v;
      s.az = mul_add(t.force, dz, s.az).v;
      const auto own = static_cast<__mmask8>(is_self >> (8 * half_block));
      s.phi = _mm512_mask_sub_pd(s.phi, static_cast<__mmask8>(~own), s.phi, t.depth.v);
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
  using lanes::F64x8;
  const F64x8 tx(x), ty(y), tz(z);
  avx512::Sums s;
  for (std::size_t k = 0; k < l.n_cells; k += 8) {  // n_cells: a multiple of 16
    const avx512::CellTerms<F64x8> t = avx512::multipole_terms(
        load(l.cx, k) - tx, load(l.cy, k) - ty, load(l.cz, k) - tz, load(l.cm, k),
        {load(l.qxx, k), load(l.qyy, k), load(l.qzz, k), load(l.qxy, k), load(l.qxz, k),
         load(l.qyz, k)});
    s.ax = (F64x8(s.ax) + t.x).v;
    s.ay = (F64x8(s.ay) + t.y).v;
    s.az = (F64x8(s.az) + t.z).v;
    if (want_potential) s.phi = (F64x8(s.phi) - t.depth).v;
  }
  const avx512::Totals t = avx512::totals(s);
  return {t.acceleration, want_potential ? t.potential : 0.0};
}
#endif

#ifdef TIDESPH_AVX512_PAIRS
// The bucket's cells and far point masses in single precision, for the AVX-512 path (in
// double they were a seventh of an evaluation at 10^5). Coordinates are taken about the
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

// The 16 lanes summed in double, in a fixed order.
__attribute__((target("avx512f"))) inline double total_single(__m512 v) {
  // (masked forms: the unmasked ones warn in GCC 12, as pair_lanes.hpp says)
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
  using lanes::F32x16;
  const F32x16 tx((x - f.origin[0]) * f.inv_length), ty((y - f.origin[1]) * f.inv_length);
  const F32x16 tz((z - f.origin[2]) * f.inv_length);
  F32x16 ax(0.0), ay(0.0), az(0.0), phi(0.0);
  for (std::size_t k = 0; k < f.n_cells; k += 16) {
    const avx512::CellTerms<F32x16> t = avx512::multipole_terms(
        load(f.cx, k) - tx, load(f.cy, k) - ty, load(f.cz, k) - tz, load(f.cm, k),
        {load(f.qxx, k), load(f.qyy, k), load(f.qzz, k), load(f.qxy, k), load(f.qxz, k),
         load(f.qyz, k)});
    ax = ax + t.x;
    ay = ay + t.y;
    az = az + t.z;
    if (want_potential) phi = phi - t.depth;
  }
  for (std::size_t k = 0; k < f.n_far; k += 16) {
    const F32x16 dx = load(f.fx, k) - tx, dy = load(f.fy, k) - ty, dz = load(f.fz, k) - tz;
    const avx512::PairTerms<F32x16> t =
        avx512::point_mass_terms(dot3(dx, dy, dz, dx, dy, dz), load(f.fm, k));
    ax = mul_add(t.force, dx, ax);
    ay = mul_add(t.force, dy, ay);
    az = mul_add(t.force, dz, az);
    if (want_potential) phi = phi - t.depth;
  }
  const Vec3 acceleration(total_single(ax.v), total_single(ay.v), total_single(az.v));
  return {f.acceleration_scale * acceleration,
          want_potential ? f.potential_scale * total_single(phi.v) : 0.0};
}
#endif

}  // namespace walk_kernels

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
#endif

}  // namespace tidesph::gravity
