#include "tidesph/domain/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tidesph::domain {

int Decomposition::owner(const Vec3& x) const {
  int node = 0;
  while (nodes_[static_cast<std::size_t>(node)].rank < 0) {
    const Cut& cut = nodes_[static_cast<std::size_t>(node)];
    node = x[cut.axis] < cut.position ? cut.lower : cut.upper;
  }
  return nodes_[static_cast<std::size_t>(node)].rank;
}

namespace {
struct RankRange {
  int node;
  int first;  // ranks [first, last)
  int last;
};

// 64 halvings take any double interval down to adjacent doubles.
constexpr int bisection_iterations = 64;
}  // namespace

Decomposition build_decomposition(const Communicator& comm, std::span<const Vec3> positions,
                                  std::span<const double> weights) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Cut> nodes{Cut{0, 0.0, -1, -1, comm.size() == 1 ? 0 : -1}};
  std::vector<int> node_of(positions.size(), 0);
  std::vector<RankRange> active;
  if (comm.size() > 1) active.push_back({0, 0, comm.size()});

  while (!active.empty()) {
    const std::size_t m = active.size();
    std::vector<int> slot_of(nodes.size(), -1);
    for (std::size_t k = 0; k < m; ++k)
      slot_of[static_cast<std::size_t>(active[k].node)] = static_cast<int>(k);

    // Bounding box and weight of each active node's particles.
    std::vector<double> lo(3 * m, inf), hi(3 * m, -inf), total(m, 0.0);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const int k = slot_of[static_cast<std::size_t>(node_of[i])];
      if (k < 0) continue;
      const auto uk = static_cast<std::size_t>(k);
      for (int d = 0; d < 3; ++d) {
        lo[3 * uk + d] = std::min(lo[3 * uk + d], positions[i][d]);
        hi[3 * uk + d] = std::max(hi[3 * uk + d], positions[i][d]);
      }
      total[uk] += weights[i];
    }
    comm.min(lo);
    comm.max(hi);
    comm.sum(total);

    std::vector<int> axis(m, 0);
    std::vector<double> left(m), right(m), target(m);
    for (std::size_t k = 0; k < m; ++k) {
      double longest = -1.0;
      for (int d = 0; d < 3; ++d) {
        const double extent = hi[3 * k + d] - lo[3 * k + d];
        if (extent > longest) {
          longest = extent;
          axis[k] = d;
        }
      }
      if (!(longest >= 0.0)) {  // no particles in this node: any cut will do
        left[k] = right[k] = 0.0;
      } else {
        left[k] = lo[3 * k + axis[k]];
        right[k] = std::nextafter(hi[3 * k + axis[k]], inf);
      }
      const int n = active[k].last - active[k].first;
      target[k] = total[k] * static_cast<double>(n / 2) / static_cast<double>(n);
    }

    // Bisection for the smallest cut with at least the target weight below it.
    std::vector<double> below(m);
    for (int iteration = 0; iteration < bisection_iterations; ++iteration) {
      std::fill(below.begin(), below.end(), 0.0);
      std::vector<double> mid(m);
      for (std::size_t k = 0; k < m; ++k) mid[k] = 0.5 * (left[k] + right[k]);
      for (std::size_t i = 0; i < positions.size(); ++i) {
        const int k = slot_of[static_cast<std::size_t>(node_of[i])];
        if (k < 0) continue;
        const auto uk = static_cast<std::size_t>(k);
        if (positions[i][axis[uk]] < mid[uk]) below[uk] += weights[i];
      }
      comm.sum(below);
      for (std::size_t k = 0; k < m; ++k) {
        if (below[k] >= target[k])
          right[k] = mid[k];
        else
          left[k] = mid[k];
      }
    }

    std::vector<RankRange> next;
    for (std::size_t k = 0; k < m; ++k) {
      const RankRange range = active[k];
      const int split_rank = range.first + (range.last - range.first) / 2;
      const int lower = static_cast<int>(nodes.size());
      const int upper = lower + 1;
      auto& cut = nodes[static_cast<std::size_t>(range.node)];
      cut.axis = axis[k];
      cut.position = right[k];
      cut.lower = lower;
      cut.upper = upper;
      const RankRange lower_range{lower, range.first, split_rank};
      const RankRange upper_range{upper, split_rank, range.last};
      for (const RankRange& child : {lower_range, upper_range}) {
        const bool leaf = child.last - child.first == 1;
        nodes.push_back(Cut{0, 0.0, -1, -1, leaf ? child.first : -1});
        if (!leaf) next.push_back(child);
      }
    }
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const Cut& cut = nodes[static_cast<std::size_t>(node_of[i])];
      if (cut.rank >= 0) continue;
      node_of[i] = positions[i][cut.axis] < cut.position ? cut.lower : cut.upper;
    }
    active.swap(next);
  }
  return Decomposition(std::move(nodes));
}

double load_imbalance(const Communicator& comm, std::span<const double> weights) {
  double mine = 0.0;
  for (double w : weights) mine += w;
  const double total = comm.sum(mine);
  const double largest = comm.max(mine);
  if (total <= 0.0) return 1.0;
  return largest * comm.size() / total;
}

}  // namespace tidesph::domain
