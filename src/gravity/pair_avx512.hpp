#pragma once
// The pair terms of softened_pair.hpp, 8 lanes at a time by AVX-512 intrinsics, for the loops
// that gravity/direct.cpp and gravity/tree_kernels.hpp write by hand where the CPU has AVX-512
// (chosen at run time; the portable loops stay beside them, and the tests compare the two).
//
// Why by hand: compiled from C++, 1/sqrt and 1/u become vsqrtpd and vdivpd, ~30 cycles a
// vector on Intel cores and most of those loops' time. Here 1/r comes from vrsqrt14pd
// (relative error < 2^-14) and two Newton steps (2^-28, then a few ulp); r itself is r^2 / r.
// exp and erf are libmvec's 8-lane functions, as the compiled loops call them. Masked forms
// of min, max and the gathers throughout: GCC 12 warns (-Wmaybe-uninitialized) about the
// undefined source register that the unmasked forms pass. Internal to src/gravity: its
// contents exist, and may be used, only where it defines TIDESPH_AVX512_PAIRS.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(TIDESPH_LIBMVEC)
#define TIDESPH_AVX512_PAIRS 1

#include "../core/avx512.hpp"
#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/gravity/softened_pair.hpp"

namespace tidesph::gravity::avx512 {

using tidesph::avx512::available;
using tidesph::avx512::total;

}  // namespace tidesph::gravity::avx512

// Everything below is compiled for AVX-512 (the structs' constructors too), and called only
// where available() holds.
#pragma GCC push_options
#pragma GCC target("avx512f")

namespace tidesph::gravity::avx512 {

// 1/sqrt(x) to a few ulp for normal x > 0 (x = 0 gives NaN: callers select such lanes away).
inline __m512d inverse_sqrt(__m512d x) {
  const __m512d half_x = _mm512_mul_pd(x, _mm512_set1_pd(0.5));
  const __m512d three_halves = _mm512_set1_pd(1.5);
  __m512d y = _mm512_maskz_rsqrt14_pd(0xff, x);  // (the unmasked form warns in GCC 12)
  for (int step = 0; step < 2; ++step)
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(half_x, _mm512_mul_pd(y, y), three_halves));
  return y;
}

// Running sums of the pull and potential, element k in lane k mod 8: lane_sum's order, so
// adding whole blocks of 8 here and taking total() sums as a stored array through LaneSum.
struct Sums {
  __m512d ax, ay, az, phi;
  // Defined here, so that it is compiled for AVX-512 (an implicit one would be defined where
  // first used, outside this region).
  Sums()
      : ax(_mm512_setzero_pd()),
        ay(_mm512_setzero_pd()),
        az(_mm512_setzero_pd()),
        phi(_mm512_setzero_pd()) {}
};

// The four totals. Call only from code compiled for AVX-512: an __m512d passed by value
// between the two kinds of code changes its calling convention (GCC's -Wpsabi).
struct Totals {
  Vec3 acceleration;
  double potential;
};

inline Totals totals(const Sums& s) {
  return {Vec3(total(s.ax), total(s.ay), total(s.az)), total(s.phi)};
}

// Adds, in the lanes of `acts`, force * (dx, dy, dz) to the pull and -phi to the potential.
inline void add(Sums& s, __mmask8 acts, __m512d force, __m512d dx, __m512d dy, __m512d dz,
                __m512d phi) {
  s.ax = _mm512_mask_add_pd(s.ax, acts, s.ax, _mm512_mul_pd(force, dx));
  s.ay = _mm512_mask_add_pd(s.ay, acts, s.ay, _mm512_mul_pd(force, dy));
  s.az = _mm512_mask_add_pd(s.az, acts, s.az, _mm512_mul_pd(force, dz));
  s.phi = _mm512_mask_sub_pd(s.phi, acts, s.phi, phi);
}

// Point masses m at r^2 (newtonian_terms): force m / r^3, phi m / r.
struct Terms {
  __m512d force, phi;
};

inline Terms newtonian(__m512d r2, __m512d m) {
  const __m512d inv_r = inverse_sqrt(r2);
  const __m512d m_inv_r = _mm512_mul_pd(m, inv_r);
  return {_mm512_mul_pd(_mm512_mul_pd(m_inv_r, inv_r), inv_r), m_inv_r};
}

// Offsets (x_j - x) of 8 points of structure-of-arrays coordinates from k on, and r^2.
struct Offsets {
  __m512d dx, dy, dz, r2;
};

inline Offsets offsets(const double* x, const double* y, const double* z, std::size_t k, __m512d tx,
                       __m512d ty, __m512d tz) {
  const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(x + k), tx);
  const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(y + k), ty);
  const __m512d dz = _mm512_sub_pd(_mm512_loadu_pd(z + k), tz);
  return {dx, dy, dz, _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)))};
}

// Adds the point masses [begin, end) (end - begin a multiple of 8) to s, for a target at t.
inline void add_point_masses(Sums& s, const double* x, const double* y, const double* z,
                             const double* m, std::size_t begin, std::size_t end,
                             const double (&t)[3]) {
  const __m512d tx = _mm512_set1_pd(t[0]), ty = _mm512_set1_pd(t[1]), tz = _mm512_set1_pd(t[2]);
  for (std::size_t k = begin; k < end; k += 8) {
    const Offsets d = offsets(x, y, z, k, tx, ty, tz);
    const Terms p = newtonian(d.r2, _mm512_loadu_pd(m + k));
    add(s, 0xff, p.force, d.dx, d.dy, d.dz, p.phi);
  }
}

// Gaussian clouds (softened_terms, same clamps and series): force m [bracket] / h^3, phi m
// times its potential. At u = 0 (the target itself, coincident points) the series and the
// limit are taken, as there.
inline Terms softened(__m512d r2, __m512d inv_h, __m512d m, const ArgumentBounds& bounds) {
  const __m512d two_over_sqrt_pi = _mm512_set1_pd(2.0 / sqrt_pi);
  const __m512d u2 = _mm512_mul_pd(_mm512_mul_pd(r2, inv_h), inv_h);
  const __m512d inv_u = inverse_sqrt(u2);  // NaN at u = 0, selected away below
  const __m512d u = _mm512_mul_pd(u2, inv_u);
  const __m512d ef = _ZGVeN8v_erf(_mm512_maskz_min_pd(0xff, u, _mm512_set1_pd(bounds.erf_ceiling)));
  const __m512d e = _ZGVeN8v_exp(_mm512_maskz_max_pd(0xff, _mm512_sub_pd(_mm512_setzero_pd(), u2),
                                                     _mm512_set1_pd(bounds.exp_floor)));
  // (2/sqrt(pi)) (2/3 + u2 (-2/5 + u2 (1/7 + u2 (-1/27 + u2 / 132))))
  __m512d series = _mm512_fmadd_pd(u2, _mm512_set1_pd(1.0 / 132.0), _mm512_set1_pd(-1.0 / 27.0));
  series = _mm512_fmadd_pd(u2, series, _mm512_set1_pd(1.0 / 7.0));
  series = _mm512_fmadd_pd(u2, series, _mm512_set1_pd(-2.0 / 5.0));
  series = _mm512_mul_pd(two_over_sqrt_pi, _mm512_fmadd_pd(u2, series, _mm512_set1_pd(2.0 / 3.0)));
  const __m512d inv_u3 = _mm512_mul_pd(_mm512_mul_pd(inv_u, inv_u), inv_u);
  const __m512d full =
      _mm512_mul_pd(_mm512_fnmadd_pd(_mm512_mul_pd(two_over_sqrt_pi, u), e, ef), inv_u3);
  const __mmask8 small =
      _mm512_cmp_pd_mask(u2, _mm512_set1_pd(series_below_u * series_below_u), _CMP_LT_OQ);
  const __m512d bracket = _mm512_mask_blend_pd(small, full, series);
  const __m512d inv_h3 = _mm512_mul_pd(_mm512_mul_pd(inv_h, inv_h), inv_h);
  // Below u = 1e-8 erf(u) / u is 2 / sqrt(pi) to rounding (softened_potential's limit); and
  // there 1/u from vrsqrt14pd overflows in the Newton steps (u^2 < ~5.6e-309) or is NaN (u = 0).
  const __mmask8 at_zero = _mm512_cmp_pd_mask(u2, _mm512_set1_pd(1e-16), _CMP_LT_OQ);
  const __m512d potential =
      _mm512_mask_blend_pd(at_zero, _mm512_mul_pd(_mm512_mul_pd(ef, inv_h), inv_u),
                           _mm512_mul_pd(two_over_sqrt_pi, inv_h));
  return {_mm512_mul_pd(_mm512_mul_pd(m, inv_h3), bracket), _mm512_mul_pd(m, potential)};
}

}  // namespace tidesph::gravity::avx512

#pragma GCC pop_options

#endif
