#include "tidesph/gravity/direct.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "tidesph/core/threads.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/tree/octree.hpp"

#include "../core/clones.hpp"
#include "pair_lanes.hpp"

namespace tidesph::gravity {

// Named, not anonymous: the clones of its loops (core/clones.hpp) have external linkage, and so
// must the types they take.
namespace direct_kernels {

using namespace portable_lanes;

// Sources are taken a chunk at a time, so one target's per-pair terms stay in L1 cache.
constexpr std::size_t chunk = 256;

// The sources as structures of arrays in (Morton key, id) order in the cube around them all
// (the same order on every rank, which all hold every source), so a chunk of consecutive
// sources is compact in space; padded to a whole number of chunks with massless entries far
// away (their terms are exactly zero) under an id no particle has, so no loop has a scalar
// remainder. Per chunk: the box of its sources and their largest h. The AVX-512 loops stop at
// `lanes_end`, the sources rounded up to a whole vector: the padding beyond it would only add
// zeros (at N = 400, a fifth of the pairs of the two chunks).
struct Sources {
  std::vector<double> x, y, z, m, inv_h, h2;
  std::vector<ParticleId> id;
  std::size_t lanes_end = 0;
  std::vector<tree::Box> box;
  std::vector<double> h_max;
};

Sources sorted_sources(const GravitySources& in) {
  const std::size_t n_in = in.id.size();
  const tree::Cube cube = tree::bounding_cube(in.position);
  std::vector<std::pair<std::uint64_t, std::size_t>> key(n_in);
  for (std::size_t j = 0; j < n_in; ++j) key[j] = {tree::morton_key(in.position[j], cube), j};
  // Ties of key are broken by index, that is by id: the sources come in ascending id.
  std::sort(key.begin(), key.end());
  const std::size_t n = (n_in + chunk - 1) / chunk * chunk;
  const double far = 1e100;  // r^2 and 1/r^3 stay normal numbers (no slow subnormals)
  Sources s;
  s.x.assign(n, far);
  s.y.assign(n, far);
  s.z.assign(n, far);
  s.m.assign(n, 0.0);
  s.inv_h.assign(n, 1.0);
  s.h2.assign(n, 1.0);
  s.id.assign(n, std::numeric_limits<ParticleId>::max());
  s.box.resize(n / chunk);
  s.h_max.assign(n / chunk, 0.0);
  s.lanes_end = (n_in + 7) / 8 * 8;
  for (std::size_t k = 0; k < n_in; ++k) {
    const std::size_t j = key[k].second;
    const double h = in.smoothing_length[j];
    s.x[k] = in.position[j][0];
    s.y[k] = in.position[j][1];
    s.z[k] = in.position[j][2];
    s.m[k] = in.mass[j];
    s.inv_h[k] = 1.0 / h;
    s.h2[k] = h * h;
    s.id[k] = in.id[j];
    s.box[k / chunk].add(s.x[k], s.y[k], s.z[k]);
    s.h_max[k / chunk] = std::max(s.h_max[k / chunk], h);
  }
  return s;
}

struct Terms {
  double ax[chunk], ay[chunk], az[chunk], phi[chunk];
};

// Whether every pair of chunk c with a target at `position` is beyond u = newtonian_beyond_u:
// h_ij <= max(h_i, h_j), so beyond that of the larger (target_h > 0: symmetric softening).
inline bool all_newtonian(const Sources& s, std::size_t c, const double (&position)[3],
                          double target_h) {
  const double reach = newtonian_beyond_u * std::max(s.h_max[c], target_h);
  return tree::distance_squared(s.box[c], position) > reach * reach;
}

struct TargetTotals {
  Vec3 acceleration;
  double potential;
};

// softened_chunk, newtonian_chunk and target_terms, once per clone (direct_loops.hpp).
#define TIDESPH_CLONED_LOOPS "../gravity/direct_loops.hpp"
#include "../core/clone_regions.inc"

#ifdef TIDESPH_AVX512_PAIRS
// softened_chunk, and newtonian_chunk as avx512::add_point_masses, where the CPU has AVX-512, by
// hand (pair_lanes.hpp: the same formulas, 1/r and r from vrsqrt14pd and two Newton steps; a few
// ulp from the portable loops), adding into running sums in lane_sum's order instead of storing the
// terms.
__attribute__((target("avx512f"))) void softened_chunk_avx512(const Sources& s, std::size_t begin,
                                                              std::size_t end, double x, double y,
                                                              double z, ParticleId self,
                                                              double target_h2,
                                                              avx512::Sums& sums) {
  static_assert(sizeof(ParticleId) == 8);
  using lanes::F64x8;
  const F64x8 tx(x), ty(y), tz(z), th2(target_h2);
  const __m512i own_id = _mm512_set1_epi64(static_cast<long long>(self));
  const bool symmetric = target_h2 > 0.0;
  const ArgumentBounds bounds;
  const F64x8 erf_at_ceiling = lanes::erf_of(F64x8(bounds.erf_ceiling));
  const F64x8 far_u2(newtonian_beyond_u * newtonian_beyond_u);
  for (std::size_t k = begin; k < end; k += 8) {
    const auto [dx, dy, dz, r2] =
        avx512::offsets(s.x.data(), s.y.data(), s.z.data(), k, tx, ty, tz);
    const F64x8 inv_h = symmetric ? avx512::symmetric_inverse_h(th2, F64x8::load(s.h2.data() + k))
                                  : F64x8::load(s.inv_h.data() + k);
    const F64x8 m = F64x8::load(s.m.data() + k);
    // Where all 8 pairs are beyond u = newtonian_beyond_u (the chunk may not be), the same
    // terms without erf and exp: in a disrupted star's debris most of them are.
    const F64x8 u2 = r2 * inv_h * inv_h;
    const avx512::PairTerms<F64x8> t = (far_u2 <= u2).bits == 0xff
                                           ? avx512::far_cloud_terms(u2, inv_h, m, erf_at_ceiling)
                                           : avx512::softened_cloud_terms(r2, inv_h, m, bounds);
    const __mmask8 own = _mm512_cmpeq_epi64_mask(_mm512_loadu_si512(s.id.data() + k), own_id);
    avx512::add(sums, static_cast<__mmask8>(~own), t.force, dx, dy, dz, t.depth);
  }
}

// One target's pull and potential / G from every chunk.
__attribute__((target("avx512f"))) avx512::Totals target_terms_avx512(const Sources& s,
                                                                      const double (&position)[3],
                                                                      ParticleId self,
                                                                      double target_h) {
  avx512::Sums sums;
  const double target_h2 = target_h * target_h;
  for (std::size_t c = 0; c < s.box.size(); ++c) {
    const std::size_t end = std::min((c + 1) * chunk, s.lanes_end);
    if (all_newtonian(s, c, position, target_h))
      avx512::add_point_masses(sums, s.x.data(), s.y.data(), s.z.data(), s.m.data(), c * chunk, end,
                               position);
    else
      softened_chunk_avx512(s, c * chunk, end, position[0], position[1], position[2], self,
                            target_h2, sums);
  }
  return avx512::totals(sums);
}
#endif

}  // namespace direct_kernels

using namespace direct_kernels;

void add_direct_gravity(const GravitySources& sources, std::span<const ParticleId> target_id,
                        std::span<const Vec3> target_position, double gravitational_constant,
                        std::span<Vec3> acceleration, std::span<double> potential,
                        std::span<const double> target_h, bool portable_kernels) {
  const bool want_potential = !potential.empty();
  const bool symmetric = !target_h.empty();
  const Sources s = sorted_sources(sources);
#ifdef TIDESPH_AVX512_PAIRS
  const bool hand_vectorised = avx512::available() && !portable_kernels;
#else
  (void)portable_kernels;
  const bool hand_vectorised = false;
#endif
  // Blocks of targets shared among the threads (core/threads.hpp), each with its own terms; a
  // target's sum does not depend on which thread took it.
  constexpr std::size_t block = 16;
  const std::size_t n_targets = target_id.size();
  core::parallel_for(
      (n_targets + block - 1) / block, [] { return Terms{}; },
      [&](Terms& terms, std::size_t k) {
        for (std::size_t i = k * block; i < std::min(n_targets, (k + 1) * block); ++i) {
          const Vec3 xi = target_position[i];
          const double position[3] = {xi[0], xi[1], xi[2]};
          if (hand_vectorised) {
#ifdef TIDESPH_AVX512_PAIRS
            const avx512::Totals t =
                target_terms_avx512(s, position, target_id[i], symmetric ? target_h[i] : 0.0);
            acceleration[i] += gravitational_constant * t.acceleration;
            if (want_potential) potential[i] = gravitational_constant * t.potential;
#endif
            continue;
          }
          const TargetTotals t = TIDESPH_CLONE_OF(target_terms)(
              s, position, target_id[i], symmetric ? target_h[i] : 0.0, want_potential, terms);
          acceleration[i] += gravitational_constant * t.acceleration;
          if (want_potential) potential[i] = gravitational_constant * t.potential;
        }
      });
}

}  // namespace tidesph::gravity
