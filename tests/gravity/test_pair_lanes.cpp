// The AVX-512 lanes of the pair formulas (src/gravity/pair_formulas.hpp), internal to
// src/gravity and so included from there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "../../src/gravity/pair_lanes.hpp"

namespace tidesph::gravity {
namespace {

#ifdef TIDESPH_AVX512_PAIRS
struct Lanes {
  double force[8], depth[8];
};

// far_cloud_terms and softened_cloud_terms on 8 pairs at u^2 = u2[k] (r^2 = u2 / inv_h^2).
__attribute__((target("avx512f"))) void both_ways(const double (&u2)[8], const double (&inv_h)[8],
                                                  const double (&m)[8], Lanes& far, Lanes& full) {
  using lanes::F64x8;
  const ArgumentBounds bounds;
  const F64x8 ih = F64x8::load(inv_h), mass = F64x8::load(m);
  const F64x8 r2 = F64x8::load(u2) / (ih * ih);
  const F64x8 u2_again = r2 * ih * ih;  // as the loop computes it from r^2
  const avx512::PairTerms<F64x8> a =
      avx512::far_cloud_terms(u2_again, ih, mass, lanes::erf_of(F64x8(bounds.erf_ceiling)));
  const avx512::PairTerms<F64x8> b = avx512::softened_cloud_terms(r2, ih, mass, bounds);
  _mm512_storeu_pd(far.force, a.force.v);
  _mm512_storeu_pd(far.depth, a.depth.v);
  _mm512_storeu_pd(full.force, b.force.v);
  _mm512_storeu_pd(full.depth, b.depth.v);
}
#endif

TEST(PairLanes, FarTermsAreTheFullTermsBitForBitBeyondTheNewtonianRadius) {
  // The direct sum takes a group of 8 pairs without erf and exp where all lie beyond
  // u = newtonian_beyond_u, claiming the very bits of the full formula (so that no trajectory
  // changes). Checked on 8 x 20000 pairs from u = 6.5 to 10^6, with random h and m: one
  // differing bit fails. At u = 6 the dropped term 2 u e^{-u^2} / sqrt(pi) = 1.6e-15 is some
  // ulp of erf, so there the two must differ: a threshold set too low would show.
#ifndef TIDESPH_AVX512_PAIRS
  GTEST_SKIP() << "no AVX-512 pair loops in this build";
#else
  if (!avx512::available()) GTEST_SKIP() << "the CPU has no AVX-512";
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> log_u(std::log(newtonian_beyond_u), std::log(1e6));
  std::uniform_real_distribution<double> spread(0.5, 2.0);
  std::size_t checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    double u2[8], inv_h[8], m[8];
    for (int k = 0; k < 8; ++k) {
      const double u = trial == 0 && k == 0 ? newtonian_beyond_u : std::exp(log_u(gen));
      inv_h[k] = 10.0 * spread(gen);
      m[k] = spread(gen);
      u2[k] = u * u;
    }
    Lanes far{}, full{};
    both_ways(u2, inv_h, m, far, full);
    for (int k = 0; k < 8; ++k) {
      // u^2 from r^2 may round just below newtonian_beyond_u^2: the loop would not take those.
      if (u2[k] / (inv_h[k] * inv_h[k]) * inv_h[k] * inv_h[k] <
          newtonian_beyond_u * newtonian_beyond_u)
        continue;
      ++checked;
      ASSERT_EQ(std::memcmp(&far.force[k], &full.force[k], sizeof(double)), 0)
          << "u^2 = " << u2[k] << ": " << far.force[k] << " vs " << full.force[k];
      ASSERT_EQ(std::memcmp(&far.depth[k], &full.depth[k], sizeof(double)), 0) << "u^2 = " << u2[k];
    }
  }
  EXPECT_GT(checked, 150000u);
  double u2[8], inv_h[8], m[8];
  for (int k = 0; k < 8; ++k) u2[k] = 36.0 * (1.0 + 1e-3 * k), inv_h[k] = 3.0, m[k] = 1.0;
  Lanes far{}, full{};
  both_ways(u2, inv_h, m, far, full);
  int differ = 0;
  for (int k = 0; k < 8; ++k) differ += far.force[k] != full.force[k] ? 1 : 0;
  EXPECT_GT(differ, 0) << "at u = 6 the term e^{-u^2} still shows";
#endif
}

}  // namespace
}  // namespace tidesph::gravity
