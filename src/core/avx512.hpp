#pragma once
// What every hand-written AVX-512 loop shares (tree/neighbours.cpp, gravity/pair_lanes.hpp,
// sph/sums.cpp): the run-time check that picks them, libmvec's 8-lane exp and erf, and the
// horizontal sum in lane_sum's order. Internal to src/: its contents exist only where it
// defines TIDESPH_AVX512 (GCC on x86-64), and the functions compiled for AVX-512 may be called
// only where available() holds, from code compiled for AVX-512 too (an __m512d passed by value
// across the two kinds of code changes its calling convention: GCC's -Wpsabi).

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TIDESPH_AVX512 1

#include <immintrin.h>

#include "tidesph/core/vector_math.hpp"

namespace tidesph::avx512 {

// Whether the CPU has AVX-512F (asked once).
inline bool available() {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  return avx512;
}

}  // namespace tidesph::avx512

#pragma GCC push_options
#pragma GCC target("avx512f")

// glibc's libmvec, the AVX-512 variants of exp and erf (GLIBC_2.22 and 2.35): call only where
// the build found libmvec (TIDESPH_LIBMVEC).
extern "C" __m512d _ZGVeN8v_exp(__m512d);
extern "C" __m512d _ZGVeN8v_erf(__m512d);

namespace tidesph::avx512 {

// The lanes of v added pairwise, as LaneSum::total: running sums that take element k into lane
// k mod 8 and end here sum as lane_sum does over the stored elements.
inline double total(__m512d v) {
  alignas(64) double a[vector_lanes];
  _mm512_store_pd(a, v);
  return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
}

}  // namespace tidesph::avx512

#pragma GCC pop_options

#endif
