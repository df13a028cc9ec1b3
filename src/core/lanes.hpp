#pragma once
// Lane types for the formulas that the portable and the AVX-512 loops share: each hot formula
// (a pair's gravity, a cell's multipole, an SPH pair's terms) is written once, as a template over
// the lane type, and evaluated on
//   - double: one lane of a portable loop (the compiler vectorises the loop around it);
//   - F64x8 and F32x16: 8 doubles or 16 floats in an AVX-512 register, for the loops written
//     with intrinsics (where the compiler's own vectorisation is slower; the kernels say why).
// Every operation a formula uses is defined here for each type, so a formula names only
// arithmetic. The two kinds round alike except where a type says otherwise: mul_add is fused on
// AVX-512 (one rounding) and a * b + c on double (fused or not as the compiler contracts it), and
// inverse_sqrt is 1 / sqrt(x) on double but vrsqrt14 with Newton steps on AVX-512.
//
// A formula evaluated on the AVX-512 types must be compiled for AVX-512, so the headers of
// formulas carry no include guard and are included twice: once in a portable namespace and once
// inside a `#pragma GCC target("avx512f")` region, in a namespace of its own (as Highway's
// per-target namespaces do). Internal to src/.

#include <algorithm>
#include <cmath>
#include <vector>

#include "avx512.hpp"
#include "tidesph/core/vector_math.hpp"

// Lane operations and formulas are always inlined: a call that passed a vector by value would
// cost more than most formulas, and a portable loop vectorises only what is inlined into it.
#define TIDESPH_LANE_INLINE [[gnu::always_inline]] inline

namespace tidesph::lanes {

// The portable lane: a double, its masks bools.
TIDESPH_LANE_INLINE double mul_add(double a, double b, double c) { return a * b + c; }
TIDESPH_LANE_INLINE double mul_sub(double a, double b, double c) { return a * b - c; }
TIDESPH_LANE_INLINE double neg_mul_add(double a, double b, double c) { return c - a * b; }
TIDESPH_LANE_INLINE double select(bool m, double yes, double no) { return m ? yes : no; }
TIDESPH_LANE_INLINE double min_of(double a, double b) { return std::min(a, b); }
TIDESPH_LANE_INLINE double max_of(double a, double b) { return std::max(a, b); }
TIDESPH_LANE_INLINE double inverse_sqrt(double x) { return 1.0 / std::sqrt(x); }
// exp and erf unqualified: in a vectorised loop GCC calls libmvec's forms (vector_math.hpp).
TIDESPH_LANE_INLINE double exp_of(double x) { return exp(x); }
TIDESPH_LANE_INLINE double erf_of(double x) { return erf(x); }

// sqrt(x) and 1 / sqrt(x).
template <class Lane>
struct Root {
  Lane root, inverse;
};
TIDESPH_LANE_INLINE Root<double> sqrt_and_inverse(double x) {
  const double r = std::sqrt(x);
  return {r, 1.0 / r};
}

// What the lane types build from their primitives: written once, defined for each type (a
// template would be compiled outside the AVX-512 region, see above).
// a . b, summed x, y, z: a_z b_z + (a_y b_y + a_x b_x).
#define TIDESPH_LANE_DOT(Lane)                                                          \
  TIDESPH_LANE_INLINE Lane dot3(Lane ax, Lane ay, Lane az, Lane bx, Lane by, Lane bz) { \
    return mul_add(az, bz, mul_add(ay, by, ax * bx));                                   \
  }
// exp(-u2), its argument clamped into libmvec's fast range (ArgumentBounds).
#define TIDESPH_LANE_GAUSSIAN(Lane)                                          \
  TIDESPH_LANE_INLINE Lane gaussian(Lane u2, const ArgumentBounds& bounds) { \
    return exp_of(max_of(-u2, Lane(bounds.exp_floor)));                      \
  }

TIDESPH_LANE_DOT(double)
TIDESPH_LANE_GAUSSIAN(double)

}  // namespace tidesph::lanes

#ifdef TIDESPH_AVX512
#pragma GCC push_options
#pragma GCC target("avx512f")

namespace tidesph::lanes {

// 8 doubles. Negation is 0 - x (as the hand-written loops always took it); min and max are
// vminpd and vmaxpd, whose NaN rule (the second operand) the formulas rely on where 1/sqrt(0)
// makes a NaN that a select then drops.
struct Mask8 {
  __mmask8 bits;
};
struct F64x8 {
  __m512d v;
  F64x8() = default;
  TIDESPH_LANE_INLINE F64x8(__m512d x) : v(x) {}
  TIDESPH_LANE_INLINE explicit F64x8(double x) : v(_mm512_set1_pd(x)) {}
  TIDESPH_LANE_INLINE static F64x8 load(const double* p) { return _mm512_loadu_pd(p); }
};
TIDESPH_LANE_INLINE F64x8 operator+(F64x8 a, F64x8 b) { return _mm512_add_pd(a.v, b.v); }
TIDESPH_LANE_INLINE F64x8 operator-(F64x8 a, F64x8 b) { return _mm512_sub_pd(a.v, b.v); }
TIDESPH_LANE_INLINE F64x8 operator*(F64x8 a, F64x8 b) { return _mm512_mul_pd(a.v, b.v); }
TIDESPH_LANE_INLINE F64x8 operator/(F64x8 a, F64x8 b) { return _mm512_div_pd(a.v, b.v); }
TIDESPH_LANE_INLINE F64x8 operator-(F64x8 a) { return _mm512_sub_pd(_mm512_setzero_pd(), a.v); }
TIDESPH_LANE_INLINE Mask8 operator<(F64x8 a, F64x8 b) {
  return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)};
}
TIDESPH_LANE_INLINE Mask8 operator<=(F64x8 a, F64x8 b) {
  return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ)};
}
TIDESPH_LANE_INLINE Mask8 operator>(F64x8 a, F64x8 b) {
  return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)};
}
TIDESPH_LANE_INLINE Mask8 operator&&(Mask8 a, Mask8 b) {
  return {static_cast<__mmask8>(a.bits & b.bits)};
}
TIDESPH_LANE_INLINE Mask8 operator||(Mask8 a, Mask8 b) {
  return {static_cast<__mmask8>(a.bits | b.bits)};
}
TIDESPH_LANE_INLINE F64x8 mul_add(F64x8 a, F64x8 b, F64x8 c) {
  return _mm512_fmadd_pd(a.v, b.v, c.v);
}
TIDESPH_LANE_INLINE F64x8 mul_sub(F64x8 a, F64x8 b, F64x8 c) {
  return _mm512_fmsub_pd(a.v, b.v, c.v);
}
TIDESPH_LANE_INLINE F64x8 neg_mul_add(F64x8 a, F64x8 b, F64x8 c) {
  return _mm512_fnmadd_pd(a.v, b.v, c.v);
}
TIDESPH_LANE_INLINE F64x8 select(Mask8 m, F64x8 yes, F64x8 no) {
  return _mm512_mask_blend_pd(m.bits, no.v, yes.v);
}
// (masked forms: the unmasked ones pass an undefined source that GCC 12 warns of)
TIDESPH_LANE_INLINE F64x8 min_of(F64x8 a, F64x8 b) { return _mm512_maskz_min_pd(0xff, a.v, b.v); }
TIDESPH_LANE_INLINE F64x8 max_of(F64x8 a, F64x8 b) { return _mm512_maskz_max_pd(0xff, a.v, b.v); }
// 1/sqrt(x) to a few ulp for normal x > 0 (x = 0 gives NaN: callers select such lanes away):
// vrsqrt14pd (relative error < 2^-14) and two Newton steps (2^-28, then a few ulp). The
// compiled 1/sqrt is vsqrtpd and vdivpd, ~30 cycles a vector on Intel cores.
TIDESPH_LANE_INLINE F64x8 inverse_sqrt(F64x8 x) {
  const __m512d half_x = _mm512_mul_pd(x.v, _mm512_set1_pd(0.5));
  const __m512d three_halves = _mm512_set1_pd(1.5);
  __m512d y = _mm512_maskz_rsqrt14_pd(0xff, x.v);
  for (int step = 0; step < 2; ++step)
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(half_x, _mm512_mul_pd(y, y), three_halves));
  return y;
}
// r = x / sqrt(x), from the inverse: no square root or division.
TIDESPH_LANE_INLINE Root<F64x8> sqrt_and_inverse(F64x8 x) {
  const F64x8 inverse = inverse_sqrt(x);
  return {x * inverse, inverse};
}
#ifdef TIDESPH_LIBMVEC
TIDESPH_LANE_INLINE F64x8 exp_of(F64x8 x) { return _ZGVeN8v_exp(x.v); }
TIDESPH_LANE_INLINE F64x8 erf_of(F64x8 x) { return _ZGVeN8v_erf(x.v); }
TIDESPH_LANE_GAUSSIAN(F64x8)
#endif
TIDESPH_LANE_DOT(F64x8)
// Lanes k.. of an array of a loop's structure of arrays, loaded and stored.
TIDESPH_LANE_INLINE F64x8 load(const std::vector<double>& v, std::size_t k) {
  return F64x8::load(v.data() + k);
}
TIDESPH_LANE_INLINE void store(std::vector<double>& v, std::size_t k, F64x8 x) {
  _mm512_storeu_pd(v.data() + k, x.v);
}

// 16 floats: the tree's single-precision far field.
struct F32x16 {
  __m512 v;
  F32x16() = default;
  TIDESPH_LANE_INLINE F32x16(__m512 x) : v(x) {}
  TIDESPH_LANE_INLINE explicit F32x16(double x) : v(_mm512_set1_ps(static_cast<float>(x))) {}
  TIDESPH_LANE_INLINE static F32x16 load(const float* p) { return _mm512_loadu_ps(p); }
};
TIDESPH_LANE_INLINE F32x16 operator+(F32x16 a, F32x16 b) { return _mm512_add_ps(a.v, b.v); }
TIDESPH_LANE_INLINE F32x16 operator-(F32x16 a, F32x16 b) { return _mm512_sub_ps(a.v, b.v); }
TIDESPH_LANE_INLINE F32x16 operator*(F32x16 a, F32x16 b) { return _mm512_mul_ps(a.v, b.v); }
TIDESPH_LANE_INLINE F32x16 mul_add(F32x16 a, F32x16 b, F32x16 c) {
  return _mm512_fmadd_ps(a.v, b.v, c.v);
}
TIDESPH_LANE_INLINE F32x16 mul_sub(F32x16 a, F32x16 b, F32x16 c) {
  return _mm512_fmsub_ps(a.v, b.v, c.v);
}
// 1/sqrt(x) to ~2^-23 for normal x > 0: vrsqrt14ps (2^-14) and one Newton step.
TIDESPH_LANE_INLINE F32x16 inverse_sqrt(F32x16 x) {
  const __m512 y = _mm512_maskz_rsqrt14_ps(0xffff, x.v);
  return _mm512_mul_ps(y, _mm512_fnmadd_ps(_mm512_mul_ps(x.v, _mm512_set1_ps(0.5f)),
                                           _mm512_mul_ps(y, y), _mm512_set1_ps(1.5f)));
}
TIDESPH_LANE_DOT(F32x16)
TIDESPH_LANE_INLINE F32x16 load(const std::vector<float>& v, std::size_t k) {
  return F32x16::load(v.data() + k);
}

}  // namespace tidesph::lanes

#pragma GCC pop_options
#endif
