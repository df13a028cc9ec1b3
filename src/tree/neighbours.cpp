#include "tidesph/tree/neighbours.hpp"

#include <algorithm>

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
    if (node.leaf()) {
      candidates_.push_back(static_cast<std::uint32_t>(&node - nodes.data()));
      most += node.count();
      continue;
    }
    // Children pushed last-first, so leaves are collected in slot order.
    for (int c = node.n_children - 1; c >= 0; --c) stack_.push_back(node.first_child + c);
  }
  return most;
}

std::size_t NeighbourFinder::find(std::uint32_t slot, std::uint32_t* out) const {
  const auto& nodes = octree_.nodes();
  const double* x = octree_.x.data();
  const double* y = octree_.y.data();
  const double* z = octree_.z.data();
  const double* h = octree_.h.data();
  const double p[3] = {x[slot], y[slot], z[slot]};
  const double q2 = q_max_ * q_max_;
  const double hi2 = h[slot] * h[slot];
  std::size_t n = 0;
  for (std::uint32_t leaf : candidates_) {
    const Node& node = nodes[leaf];
    if (distance_squared(node.box, p) >= q2 * std::max(hi2, node.h_max * node.h_max)) continue;
    for (std::uint32_t j = node.begin; j < node.end; ++j) {
      const double ex = x[j] - p[0], ey = y[j] - p[1], ez = z[j] - p[2];
      const double r2 = ex * ex + ey * ey + ez * ez;
      out[n] = j;  // written always, kept only when inside: no branch to mispredict
      n += r2 < q2 * std::max(hi2, h[j] * h[j]) ? 1 : 0;
    }
  }
  return n;
}

}  // namespace tidesph::tree
