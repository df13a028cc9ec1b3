#include "tidesph/tree/neighbours.hpp"

#include <algorithm>

#include "../core/avx512.hpp"
#include "tidesph/core/vector_math.hpp"

#ifdef TIDESPH_AVX512
#define TIDESPH_COMPRESS_FIND 1
#endif

namespace tidesph::tree {

#ifdef TIDESPH_COMPRESS_FIND
namespace {

// Which of the 8 candidates from k on are neighbours of p: the portable loop's test, with r^2
// rounded as GCC 12 fuses that loop in its AVX-512 clone, fma(ez, ez, fma(ex, ex, ey ey)).
__attribute__((target("avx512f"))) inline __mmask8 kept8(const double* x, const double* y,
                                                         const double* z, const double* h2,
                                                         std::size_t k, const double (&p)[3],
                                                         double q2, double hi2) {
  const __m512d ex = _mm512_sub_pd(_mm512_loadu_pd(x + k), _mm512_set1_pd(p[0]));
  const __m512d ey = _mm512_sub_pd(_mm512_loadu_pd(y + k), _mm512_set1_pd(p[1]));
  const __m512d ez = _mm512_sub_pd(_mm512_loadu_pd(z + k), _mm512_set1_pd(p[2]));
  const __m512d r2 = _mm512_fmadd_pd(ez, ez, _mm512_fmadd_pd(ex, ex, _mm512_mul_pd(ey, ey)));
  // hi2 > h2 ? hi2 : h2, as the portable loop writes it
  const __m512d vhi2 = _mm512_set1_pd(hi2), vh2 = _mm512_loadu_pd(h2 + k);
  const __m512d h = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(vhi2, vh2, _CMP_GT_OQ), vh2, vhi2);
  return _mm512_cmp_pd_mask(r2, _mm512_mul_pd(_mm512_set1_pd(q2), h), _CMP_LT_OQ);
}

// find()'s filter where AVX-512 is present (issue 6: the compaction loop was a tenth of an
// evaluation). Per 16 candidates, two 8-wide comparisons give a mask, and the kept slots are
// packed in a register and stored whole (vpcompressd to memory is slow on some AMD cores); the
// lanes stored past the kept ones are overwritten next, or lie in out_spare. The test is the
// portable loop's expression, fused in the order GCC 12 fuses it (objdump of the clone); another
// compiler may fuse it otherwise, and the two lists could then differ on a pair whose r^2
// rounds to the cut itself: a last-bit difference of the kind the clones already have
// (vector_math.hpp), within gather_candidates' margin. On this machine the two give the same
// lists (the tests compare them) and bit-identical runs.
__attribute__((target("avx512f"))) std::size_t compress_neighbours(
    const double* x, const double* y, const double* z, const double* h2,
    const std::uint32_t* slots, std::size_t padded, const double (&p)[3], double q2, double hi2,
    std::uint32_t* out) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < padded; k += 16) {
    const auto mask = static_cast<__mmask16>(
        kept8(x, y, z, h2, k, p, q2, hi2) |
        (static_cast<unsigned>(kept8(x, y, z, h2, k + 8, p, q2, hi2)) << 8));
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
    for (auto* v : {&x_, &y_, &z_, &h2_}) v->resize(2 * padded);
    slot_.resize(2 * padded);
    keep_.resize(2 * padded);
  }
  // Their points copied into contiguous arrays, run by run.
  std::size_t at = 0;
  for (std::uint32_t k : leaves_) {
    const Node& node = nodes[k];
    for (std::uint32_t j = node.begin; j < node.end; ++j, ++at) {
      slot_[at] = j;
      x_[at] = octree_.x[j];
      y_[at] = octree_.y[j];
      z_[at] = octree_.z[j];
      h2_[at] = octree_.h[j] * octree_.h[j];
    }
  }
  // Padded to whole blocks of 16 by points that are no one's neighbour (far away, h = 0).
  for (; at < padded; ++at) {
    slot_[at] = 0;
    x_[at] = y_[at] = z_[at] = 1e150;
    h2_[at] = 0.0;
  }
  count_ = m;
  return m;
}

std::size_t NeighbourFinder::find(std::uint32_t slot, std::uint32_t* out, Path path) const {
#ifdef TIDESPH_COMPRESS_FIND
  if (path == Path::best && avx512::available()) {
    const double p[3] = {octree_.x[slot], octree_.y[slot], octree_.z[slot]};
    const double hi2 = octree_.h[slot] * octree_.h[slot];
    return compress_neighbours(x_.data(), y_.data(), z_.data(), h2_.data(), slot_.data(),
                               (count_ + 15) / 16 * 16, p, q_max_ * q_max_, hi2, out);
  }
#endif
  (void)path;
  return find_portable(slot, out);
}

TIDESPH_VECTOR_CLONES
std::size_t NeighbourFinder::find_portable(std::uint32_t slot, std::uint32_t* out) const {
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
