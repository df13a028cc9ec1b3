#pragma once
// The gravity formulas (pair_formulas.hpp) on each lane type: in gravity::portable_lanes on
// double, for the loops that gravity/direct.cpp and gravity/tree_kernels.hpp leave to the
// compiler's vectoriser, and in gravity::avx512 on 8 doubles and 16 floats, for the loops they
// write with intrinsics where the CPU has AVX-512 (chosen at run time; the tests compare the two).
//
// Why by hand: compiled from C++, 1/sqrt and 1/u become vsqrtpd and vdivpd, ~30 cycles a
// vector on Intel cores and most of those loops' time; the AVX-512 lanes take them from
// vrsqrt14pd and Newton steps (core/lanes.hpp). exp and erf are libmvec's 8-lane functions,
// as the compiled loops call them. Masked forms of min, max and the gathers throughout: GCC 12
// warns (-Wmaybe-uninitialized) about the undefined source register that the unmasked forms
// pass. Internal to src/gravity: the AVX-512 part exists, and may be used, only where this
// defines TIDESPH_AVX512_PAIRS.

#include "../core/lanes.hpp"
#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/gravity/softened_pair.hpp"

namespace tidesph::gravity::portable_lanes {
using namespace tidesph::lanes;
#include "pair_formulas.hpp"

}  // namespace tidesph::gravity::portable_lanes

#if defined(TIDESPH_AVX512) && defined(TIDESPH_LIBMVEC)
#define TIDESPH_AVX512_PAIRS 1

namespace tidesph::gravity::avx512 {

using tidesph::avx512::available;
using tidesph::avx512::total;

}  // namespace tidesph::gravity::avx512

// Everything below is compiled for AVX-512 (the structs' constructors too), and called only
// where available() holds.
#pragma GCC push_options
#pragma GCC target("avx512f")

namespace tidesph::gravity::avx512 {

using namespace tidesph::lanes;
#include "pair_formulas.hpp"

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

// Adds, in the lanes of `acts`, force * (dx, dy, dz) to the pull and -depth to the potential.
inline void add(Sums& s, __mmask8 acts, F64x8 force, F64x8 dx, F64x8 dy, F64x8 dz, F64x8 depth) {
  s.ax = _mm512_mask_add_pd(s.ax, acts, s.ax, (force * dx).v);
  s.ay = _mm512_mask_add_pd(s.ay, acts, s.ay, (force * dy).v);
  s.az = _mm512_mask_add_pd(s.az, acts, s.az, (force * dz).v);
  s.phi = _mm512_mask_sub_pd(s.phi, acts, s.phi, depth.v);
}

// Offsets d = x_j - x of 8 points of structure-of-arrays coordinates from k on, and |d|^2.
struct Offsets {
  F64x8 dx, dy, dz, r2;
};

inline Offsets offsets(const double* x, const double* y, const double* z, std::size_t k, F64x8 tx,
                       F64x8 ty, F64x8 tz) {
  const F64x8 dx = F64x8::load(x + k) - tx, dy = F64x8::load(y + k) - ty;
  const F64x8 dz = F64x8::load(z + k) - tz;
  return {dx, dy, dz, dot3(dx, dy, dz, dx, dy, dz)};
}

// Adds the point masses [begin, end) (end - begin a multiple of 8) to s, for a target at t.
inline void add_point_masses(Sums& s, const double* x, const double* y, const double* z,
                             const double* m, std::size_t begin, std::size_t end,
                             const double (&t)[3]) {
  const F64x8 tx(t[0]), ty(t[1]), tz(t[2]);
  for (std::size_t k = begin; k < end; k += 8) {
    const Offsets d = offsets(x, y, z, k, tx, ty, tz);
    const PairTerms<F64x8> p = point_mass_terms(d.r2, F64x8::load(m + k));
    add(s, 0xff, p.force, d.dx, d.dy, d.dz, p.depth);
  }
}

}  // namespace tidesph::gravity::avx512

#pragma GCC pop_options

#endif
