#include "tidesph/tree/neighbours.hpp"

#include <algorithm>

#include "tidesph/core/vector_math.hpp"

namespace tidesph::tree {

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
  if (slot_.size() < m) {
    for (auto* v : {&x_, &y_, &z_, &h2_}) v->resize(2 * m);
    slot_.resize(2 * m);
    keep_.resize(2 * m);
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
  count_ = m;
  return m;
}

TIDESPH_VECTOR_CLONES
std::size_t NeighbourFinder::find(std::uint32_t slot, std::uint32_t* out) const {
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
