#pragma once
// Wide vector units without -march=native. The force loops are compiled once per clone
// (AVX-512, AVX2+FMA, baseline x86-64; src/core/clones.hpp) and the process runs one; the
// neighbour filter's loop is multi-versioned by GCC (TIDESPH_VECTOR_CLONES), the loader picking
// the clone the CPU supports (its result is the same on each). exp and erf inside those loops
// vectorise into glibc's libmvec (declared SIMD-callable below, which <math.h> does only under
// -ffast-math); libmvec's results are within 4 ulp of the scalar functions (glibc manual,
// "Errors in Math Functions").
//
// Sums inside those loops are taken in 8 fixed lanes (lane_sum), the same on every clone, so a
// given clone's results do not depend on the decomposition; different clones may differ in the
// last bits, as their exp and erf do.

#include <cstddef>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(TIDESPH_LIBMVEC)
#define TIDESPH_VECTOR_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#pragma omp declare simd notinbranch
extern "C" double exp(double) noexcept;
#pragma omp declare simd notinbranch
extern "C" double erf(double) noexcept;
#else
#define TIDESPH_VECTOR_CLONES
#endif

namespace tidesph {

inline constexpr std::size_t vector_lanes = 8;

// A value the optimiser cannot see through. GCC 12 rewrites exp(std::max(x, c)) for a constant c
// into x < c ? exp(c) : exp(x), folding exp(c), and so hands the unclamped x to libmvec, which
// gives the lanes beyond its fast range to the scalar function one by one (the padding entries
// far away, every far pair of the direct sum). A bound made opaque before the loop keeps the
// clamp (one vmaxpd) inside it.
inline double opaque(double c) {
#if defined(__GNUC__)
  __asm__("" : "+m"(c));
#endif
  return c;
}

// The clamps of exp's and erf's arguments in the vectorised loops, where the result cannot
// change: e^-700 is below any term's ulp, and erf(6) is 1 in double precision. Made once
// before a loop, so that they stay (see opaque).
struct ArgumentBounds {
  double exp_floor = opaque(-700.0);
  double erf_ceiling = opaque(6.0);
};

// Sums in 8 lanes (element k into lane k mod 8) added pairwise at the end: a fixed order that
// the compiler can vectorise without reassociating. Blocks added one after another sum as their
// concatenation would, when every block but the last is a whole number of lanes long.
struct LaneSum {
  double acc[vector_lanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  void add(const double* v, std::size_t n) {
    std::size_t k = 0;
    for (; k + vector_lanes <= n; k += vector_lanes)
      for (std::size_t l = 0; l < vector_lanes; ++l) acc[l] += v[k + l];
    for (std::size_t l = 0; l < vector_lanes && k < n; ++k, ++l) acc[l] += v[k];
  }
  double total() const {
    return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  }
};

// Sum of v[0..n) in LaneSum's order.
inline double lane_sum(const double* v, std::size_t n) {
  LaneSum s;
  s.add(v, n);
  return s.total();
}

// Smallest of v[0..n), +inf when n = 0 (order-free, so any lane layout gives the same answer).
inline double lane_min(const double* v, std::size_t n) {
  double acc[vector_lanes];
  for (std::size_t l = 0; l < vector_lanes; ++l) acc[l] = std::numeric_limits<double>::infinity();
  std::size_t k = 0;
  for (; k + vector_lanes <= n; k += vector_lanes)
    for (std::size_t l = 0; l < vector_lanes; ++l) acc[l] = v[k + l] < acc[l] ? v[k + l] : acc[l];
  for (std::size_t l = 0; k < n; ++k, ++l) acc[l] = v[k] < acc[l] ? v[k] : acc[l];
  double m = acc[0];
  for (std::size_t l = 1; l < vector_lanes; ++l) m = acc[l] < m ? acc[l] : m;
  return m;
}

}  // namespace tidesph
