#include "tidesph/tree/neighbours.hpp"

#include <algorithm>

#include "tidesph/core/vector_math.hpp"

namespace tidesph::tree {

std::size_t NeighbourFinder::gather_candidates(const Box& targets, double h_targets) {
  const auto& nodes = octree_.nodes();
  candidates_.clear();
  if (nodes.empty()) return 0;
  stack_.assign(1, 0);
  std::size_t most = 0;
  while (!stack_.empty()) {
    const Node& node = nodes[static_cast<std::size_t>(stack_.back())];
    stack_.pop_back();
    const double reach = q_max_ * std::max(h_targets, node.h_max);
    if (distance_squared(targets, node.box) >= reach * reach) continue;
    if (node.leaf() || node.count() <= group_size_) {
      candidates_.push_back(static_cast<std::uint32_t>(&node - nodes.data()));
      most += node.count();
      if (keep_.size() < most) {
        keep_.resize(2 * most);
        slots_.resize(2 * most);
      }
      continue;
    }
    // Children pushed last-first, so leaves are collected in slot order.
    for (int c = node.n_children - 1; c >= 0; --c) stack_.push_back(node.first_child + c);
  }
  return most;
}

TIDESPH_VECTOR_CLONES
std::size_t NeighbourFinder::find(std::uint32_t slot, std::uint32_t* out) const {
  const auto& nodes = octree_.nodes();
  const double* __restrict x = octree_.x.data();
  const double* __restrict y = octree_.y.data();
  const double* __restrict z = octree_.z.data();
  const double* __restrict h = octree_.h.data();
  const double p[3] = {x[slot], y[slot], z[slot]};
  const double q2 = q_max_ * q_max_;
  const double hi2 = h[slot] * h[slot];
  // 1. The slots of the candidate groups in reach of this target, in slot order ...
  std::uint32_t* __restrict which = slots_.data();
  std::size_t m = 0;
  for (std::uint32_t group : candidates_) {
    const Node& node = nodes[group];
    if (distance_squared(node.box, p) >= q2 * std::max(hi2, node.h_max * node.h_max)) continue;
    for (std::uint32_t j = node.begin; j < node.end; ++j) which[m++] = j;
  }
  // 2. ... which of them are neighbours (one long loop the compiler vectorises) ...
  std::uint32_t* __restrict keep = keep_.data();
#pragma omp simd
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t j = which[k];
    const double ex = x[j] - p[0], ey = y[j] - p[1], ez = z[j] - p[2];
    const double r2 = ex * ex + ey * ey + ez * ez;
    const double hj2 = h[j] * h[j];
    keep[k] = r2 < q2 * (hi2 > hj2 ? hi2 : hj2) ? 1u : 0u;
  }
  // 3. ... kept in order: written always, counted only when kept (no branch to mispredict).
  std::size_t n = 0;
  for (std::size_t k = 0; k < m; ++k) {
    out[n] = which[k];
    n += keep[k];
  }
  return n;
}

}  // namespace tidesph::tree
