#include "tidesph/tree/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../core/avx512.hpp"
#include "tidesph/core/vector_math.hpp"

#ifdef TIDESPH_AVX512
#define TIDESPH_COMPRESS_FIND 1
#endif

namespace tidesph::tree {

#ifdef TIDESPH_COMPRESS_FIND
namespace {

// Which of 8 candidates at (x, y, z) with squared smoothing lengths h2 are neighbours of p:
// the portable loop's test, with r^2 rounded as GCC 12 fuses that loop in its AVX-512 clone,
// fma(ez, ez, fma(ex, ex, ey ey)).
__attribute__((target("avx512f"))) inline __mmask8 kept_lanes(__m512d x, __m512d y, __m512d z,
                                                              __m512d h2, const double (&p)[3],
                                                              double q2, double hi2) {
  const __m512d ex = _mm512_sub_pd(x, _mm512_set1_pd(p[0]));
  const __m512d ey = _mm512_sub_pd(y, _mm512_set1_pd(p[1]));
  const __m512d ez = _mm512_sub_pd(z, _mm512_set1_pd(p[2]));
  const __m512d r2 = _mm512_fmadd_pd(ez, ez, _mm512_fmadd_pd(ex, ex, _mm512_mul_pd(ey, ey)));
  // hi2 > h2 ? hi2 : h2, as the portable loop writes it
  const __m512d vhi2 = _mm512_set1_pd(hi2);
  const __m512d h = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(vhi2, h2, _CMP_GT_OQ), h2, vhi2);
  return _mm512_cmp_pd_mask(r2, _mm512_mul_pd(_mm512_set1_pd(q2), h), _CMP_LT_OQ);
}

// The 8 candidates from k on of the contiguous copies.
__attribute__((target("avx512f"))) inline __mmask8 kept8(const double* x, const double* y,
                                                         const double* z, const double* h2,
                                                         std::size_t k, const double (&p)[3],
                                                         double q2, double hi2) {
  return kept_lanes(_mm512_loadu_pd(x + k), _mm512_loadu_pd(y + k), _mm512_loadu_pd(z + k),
                    _mm512_loadu_pd(h2 + k), p, q2, hi2);
}

// kept8 from the octree's own arrays, through the candidates' slots (the single-precision path
// keeps no double copies): the same values, so the same roundings and decisions. Lanes at or
// past `count` (padding) are never kept.
__attribute__((target("avx512f"))) inline __mmask8 kept8_by_slot(const Octree& o,
                                                                 const std::uint32_t* slots,
                                                                 std::size_t k, std::size_t count,
                                                                 const double (&p)[3], double q2,
                                                                 double hi2) {
  const auto lanes = static_cast<__mmask8>(k >= count       ? 0u
                                           : count - k >= 8 ? 0xffu
                                                            : (1u << (count - k)) - 1);
  const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slots + k));
  const __m512d none = _mm512_setzero_pd();
  const __m512d x = _mm512_mask_i32gather_pd(none, lanes, j, o.x.data(), 8);
  const __m512d y = _mm512_mask_i32gather_pd(none, lanes, j, o.y.data(), 8);
  const __m512d z = _mm512_mask_i32gather_pd(none, lanes, j, o.z.data(), 8);
  const __m512d h = _mm512_mask_i32gather_pd(none, lanes, j, o.h.data(), 8);
  return kept_lanes(x, y, z, _mm512_mul_pd(h, h), p, q2, hi2) & lanes;
}

// find()'s filter where AVX-512 is present (as compiled code the compaction loop was a tenth
// of an evaluation). Per 16 candidates, two 8-wide comparisons give a mask, and the kept slots are
// packed in a register and stored whole (vpcompressd to memory is slow on some AMD cores); the
// lanes stored past the kept ones are overwritten next, or lie in out_spare. The test is the
// portable loop's expression, fused in the order GCC 12 fuses it (objdump of the clone); another
// compiler may fuse it otherwise, and the two lists could then differ on a pair whose r^2
// rounds to the cut itself: a last-bit difference of the kind the clones already have
// (vector_math.hpp), within gather_candidates' margin. On this machine the two give the same
// lists (the tests compare them) and bit-identical runs.
__attribute__((target("avx512f"))) std::size_t compress_neighbours(
    const double* x, const double* y, const double* z, const double* h2, const std::uint32_t* slots,
    std::size_t padded, const double (&p)[3], double q2, double hi2, std::uint32_t* out) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < padded; k += 16) {
    const auto mask =
        static_cast<__mmask16>(kept8(x, y, z, h2, k, p, q2, hi2) |
                               (static_cast<unsigned>(kept8(x, y, z, h2, k + 8, p, q2, hi2)) << 8));
    const __m512i packed = _mm512_maskz_compress_epi32(mask, _mm512_loadu_si512(slots + k));
    _mm512_storeu_si512(out + n, packed);
    n += static_cast<std::size_t>(__builtin_popcount(mask));
  }
  return n;
}

// compress_neighbours with a single-precision pre-filter: 16 candidates a vector instead of 8,
// from coordinates about the bucket's centre. A candidate is kept when its float r^2 lies
// below the float cut by the relative margin `margin` (find() derives it from the float
// rounding of the coordinates, so that such a candidate passes the exact test too), dropped
// when it lies above by the margin; a block with any candidate between the two takes the
// exact double test (kept8_by_slot, kept8's from the octree's arrays) for all 16. Same lists
// as compress_neighbours, to the bit.
__attribute__((target("avx512f"))) std::size_t compress_neighbours_single(
    const NeighbourFinder::SingleCandidates& f, const Octree& octree, const std::uint32_t* slots,
    std::size_t count, const float (&pf)[3], const double (&p)[3], double q2, double hi2,
    float margin, std::uint32_t* out) {
  const std::size_t padded = (count + 15) / 16 * 16;
  const __m512 px = _mm512_set1_ps(pf[0]), py = _mm512_set1_ps(pf[1]), pz = _mm512_set1_ps(pf[2]);
  const __m512 q2f = _mm512_set1_ps(static_cast<float>(q2));
  const __m512 hi2f = _mm512_set1_ps(static_cast<float>(hi2));
  const __m512 below = _mm512_set1_ps(1.0f - margin), above = _mm512_set1_ps(1.0f + margin);
  // Local pointers: read through f inside the loop, they were reloaded after every store.
  const float* fx = f.x.data();
  const float* fy = f.y.data();
  const float* fz = f.z.data();
  const float* fh2 = f.h2.data();
  std::size_t n = 0;
  for (std::size_t k = 0; k < padded; k += 16) {
    const __m512 ex = _mm512_sub_ps(_mm512_loadu_ps(fx + k), px);
    const __m512 ey = _mm512_sub_ps(_mm512_loadu_ps(fy + k), py);
    const __m512 ez = _mm512_sub_ps(_mm512_loadu_ps(fz + k), pz);
    const __m512 r2 = _mm512_fmadd_ps(ez, ez, _mm512_fmadd_ps(ey, ey, _mm512_mul_ps(ex, ex)));
    const __m512 cut =
        _mm512_mul_ps(q2f, _mm512_maskz_max_ps(0xffff, hi2f, _mm512_loadu_ps(fh2 + k)));
    const __mmask16 inside = _mm512_cmp_ps_mask(r2, _mm512_mul_ps(cut, below), _CMP_LT_OQ);
    const __mmask16 maybe = _mm512_cmp_ps_mask(r2, _mm512_mul_ps(cut, above), _CMP_LT_OQ);
    __mmask16 mask = inside;
    if (maybe != inside)
      mask = static_cast<__mmask16>(
          kept8_by_slot(octree, slots, k, count, p, q2, hi2) |
          (static_cast<unsigned>(kept8_by_slot(octree, slots, k + 8, count, p, q2, hi2)) << 8));
    const __m512i packed = _mm512_maskz_compress_epi32(mask, _mm512_loadu_si512(slots + k));
    _mm512_storeu_si512(out + n, packed);
    n += static_cast<std::size_t>(__builtin_popcount(mask));
  }
  return n;
}

}  // namespace
#endif

std::size_t NeighbourFinder::gather_candidates(const Box& targets, double h_targets) {
  const auto& nodes = octree_.nodes();
  leaves_.clear();
  std::size_t m = 0;
  if (!nodes.empty()) stack_.assign(1, 0);
  while (!stack_.empty()) {
    const auto k = stack_.back();
    stack_.pop_back();
    const Node& node = nodes[static_cast<std::size_t>(k)];
    // 1e-12 wider than the exact filter in find(), which rounds (and may fuse multiply-adds)
    // differently: a pair at the cut is never pruned here only to be kept there.
    const double reach = q_max_ * std::max(h_targets, node.h_max) * (1.0 + 1e-12);
    if (distance_squared(targets, node.box) >= reach * reach) continue;
    if (node.leaf()) {
      leaves_.push_back(static_cast<std::uint32_t>(k));
      m += node.count();
      continue;
    }
    // Children pushed last-first, so leaves are collected in slot order.
    for (int c = node.n_children - 1; c >= 0; --c) stack_.push_back(node.first_child + c);
  }
  const std::size_t padded = (m + 15) / 16 * 16;
  if (slot_.size() < padded) {
    slot_.resize(2 * padded);
    keep_.resize(2 * padded);
  }
  std::size_t at = 0;
  for (std::uint32_t k : leaves_) {
    const Node& node = nodes[k];
    for (std::uint32_t j = node.begin; j < node.end; ++j, ++at) slot_[at] = j;
  }
  for (; at < padded; ++at) slot_[at] = 0;
  count_ = m;
  doubles_ready_ = false;
#ifdef TIDESPH_COMPRESS_FIND
  // The single-precision pre-filter reads floats and, for its rare exact checks, the octree
  // through the slots: the double copies are made only if a target needs them.
  if (avx512::available()) {
    fill_single(targets, padded);
    return m;
  }
#endif
  fill_doubles();
  return m;
}

void NeighbourFinder::fill_doubles() const {
  if (doubles_ready_) return;
  const std::size_t padded = (count_ + 15) / 16 * 16;
  if (x_.size() < padded)
    for (auto* v : {&x_, &y_, &z_, &h2_}) v->resize(2 * padded);
  // The candidates' points copied into contiguous arrays, run by run ...
  for (std::size_t k = 0; k < count_; ++k) {
    const std::uint32_t j = slot_[k];
    x_[k] = octree_.x[j];
    y_[k] = octree_.y[j];
    z_[k] = octree_.z[j];
    h2_[k] = octree_.h[j] * octree_.h[j];
  }
  // ... padded to whole blocks of 16 by points that are no one's neighbour (far away, h = 0).
  for (std::size_t k = count_; k < padded; ++k) {
    x_[k] = y_[k] = z_[k] = 1e150;
    h2_[k] = 0.0;
  }
  doubles_ready_ = true;
}

#ifdef TIDESPH_COMPRESS_FIND
// Called only where AVX-512 is present; vectorised for it (as baseline code it was 2 % of an
// evaluation).
__attribute__((target("avx512f")))
#endif
void NeighbourFinder::fill_single(const Box& targets, std::size_t padded) {
  const std::size_t m = count_;
  SingleCandidates& f = single_;
  if (f.x.size() < padded)
    for (auto* v : {&f.x, &f.y, &f.z, &f.h2}) v->resize(2 * padded);
  double extent = 0.0;  // the largest |coordinate| about the centre, of targets and candidates
  for (int d = 0; d < 3; ++d) {
    f.centre[d] = 0.5 * (targets.lo[d] + targets.hi[d]);
    extent = std::max(extent, 0.5 * (targets.hi[d] - targets.lo[d]));
  }
  const double cx = f.centre[0], cy = f.centre[1], cz = f.centre[2];
  const double* __restrict x = octree_.x.data();
  const double* __restrict y = octree_.y.data();
  const double* __restrict z = octree_.z.data();
  const double* __restrict h = octree_.h.data();
  float* __restrict fx = f.x.data();
  float* __restrict fy = f.y.data();
  float* __restrict fz = f.z.data();
  float* __restrict fh2 = f.h2.data();
  // Leaf by leaf: each holds a run of consecutive slots.
  std::size_t at = 0;
  for (std::uint32_t leaf : leaves_) {
    const Node& node = octree_.nodes()[leaf];
    const std::size_t begin = node.begin, run = node.count();
#pragma omp simd reduction(max : extent)
    for (std::size_t r = 0; r < run; ++r) {
      const std::size_t j = begin + r;
      const double ex = x[j] - cx, ey = y[j] - cy, ez = z[j] - cz;
      extent = std::max(extent, std::max(std::abs(ex), std::max(std::abs(ey), std::abs(ez))));
      fx[at + r] = static_cast<float>(ex);
      fy[at + r] = static_cast<float>(ey);
      fz[at + r] = static_cast<float>(ez);
      fh2[at + r] = static_cast<float>(h[j] * h[j]);
    }
    at += run;
  }
  for (std::size_t k = m; k < padded; ++k) {  // r^2 = inf: never a neighbour
    f.x[k] = f.y[k] = f.z[k] = std::numeric_limits<float>::infinity();
    f.h2[k] = 0.0f;
  }
  f.extent = extent;
}

std::size_t NeighbourFinder::find(std::uint32_t slot, std::uint32_t* out, Path path) const {
#ifdef TIDESPH_COMPRESS_FIND
  if (path == Path::best && avx512::available()) {
    const double p[3] = {octree_.x[slot], octree_.y[slot], octree_.z[slot]};
    const double hi2 = octree_.h[slot] * octree_.h[slot];
    // The float pre-filter's margin, relative to the cut. With u = 2^-24 and S the bucket's
    // extent about its centre: each float offset errs by at most 4 u S (two coordinates
    // rounded, then their difference), so r^2 by 8 sqrt(3) u S r plus 3 u r^2 from its three
    // roundings, and the cut by 3 u of itself. Near the cut, r >= c_i = q_max h_i, so the
    // margin 6 u + 14 u S / c_i covers it; twice that is taken (S also covers the target,
    // which sums.cpp always takes from inside the box). Where floats cannot hold the numbers
    // (the target's h^2 outside float's normal range, huge extents) or the margin grows past
    // 1e-3 (S >> h_i), the exact double test runs alone. A candidate's h^2 that overflows or
    // underflows in float (inf, 0) gives the double test's decision all the same.
    const double c_i = q_max_ * octree_.h[slot], u = 0x1p-24;
    const double extent =
        std::max({single_.extent, std::abs(p[0] - single_.centre[0]),
                  std::abs(p[1] - single_.centre[1]), std::abs(p[2] - single_.centre[2])});
    const double margin = u * (12.0 + 28.0 * extent / c_i);
    if (margin < 1e-3 && hi2 > 1e-30 && hi2 < 1e30 && extent < 1e14) {
      const float pf[3] = {static_cast<float>(p[0] - single_.centre[0]),
                           static_cast<float>(p[1] - single_.centre[1]),
                           static_cast<float>(p[2] - single_.centre[2])};
      return compress_neighbours_single(single_, octree_, slot_.data(), count_, pf, p,
                                        q_max_ * q_max_, hi2, static_cast<float>(margin), out);
    }
    fill_doubles();
    return compress_neighbours(x_.data(), y_.data(), z_.data(), h2_.data(), slot_.data(),
                               (count_ + 15) / 16 * 16, p, q_max_ * q_max_, hi2, out);
  }
#endif
  (void)path;
  return find_portable(slot, out);
}

TIDESPH_VECTOR_CLONES
std::size_t NeighbourFinder::find_portable(std::uint32_t slot, std::uint32_t* out) const {
  fill_doubles();
  const std::size_t m = count_;
  const double px = octree_.x[slot], py = octree_.y[slot], pz = octree_.z[slot];
  const double q2 = q_max_ * q_max_;
  const double hi2 = octree_.h[slot] * octree_.h[slot];
  const double* __restrict x = x_.data();
  const double* __restrict y = y_.data();
  const double* __restrict z = z_.data();
  const double* __restrict h2 = h2_.data();
  std::uint32_t* __restrict keep = keep_.data();
  // Which candidates are neighbours: one unit-stride loop the compiler vectorises ...
#pragma omp simd
  for (std::size_t k = 0; k < m; ++k) {
    const double ex = x[k] - px, ey = y[k] - py, ez = z[k] - pz;
    const double r2 = ex * ex + ey * ey + ez * ez;
    keep[k] = r2 < q2 * (hi2 > h2[k] ? hi2 : h2[k]) ? 1u : 0u;
  }
  // ... then kept in order: written always, counted only when kept (no branch to mispredict).
  const std::uint32_t* __restrict candidates = slot_.data();
  std::size_t n = 0;
  for (std::size_t k = 0; k < m; ++k) {
    out[n] = candidates[k];
    n += keep[k];
  }
  return n;
}

}  // namespace tidesph::tree
