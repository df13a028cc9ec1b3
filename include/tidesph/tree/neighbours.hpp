#pragma once
// Neighbour search in an octree: every point j with |x_i - x_j| < q_max max(h_i, h_j), by a walk
// per leaf ("bucket") of targets, then a filter per target over the bucket's candidate leaves.

#include <cstdint>
#include <vector>

#include "tidesph/tree/octree.hpp"

namespace tidesph::tree {

class NeighbourFinder {
 public:
  // Candidates are gathered as nodes of at most `group_size` points (or leaves): each is one
  // box test and one contiguous run of slots per target.
  NeighbourFinder(const Octree& octree, double q_max, std::uint32_t group_size = 32)
      : octree_(octree), q_max_(q_max), group_size_(group_size) {}

  // Collects the nodes that may hold neighbours of any target inside `targets` whose h is at
  // most `h_targets`. Returns an upper bound on the neighbours a target can have.
  std::size_t gather_candidates(const Box& targets, double h_targets);

  // The neighbours of the point in `slot` (which gather_candidates must have covered), in
  // ascending slot order, the point itself included; returns their number. `out` must hold at
  // least the bound gather_candidates returned.
  std::size_t find(std::uint32_t slot, std::uint32_t* out) const;

 private:
  const Octree& octree_;
  double q_max_;
  std::uint32_t group_size_;
  std::vector<std::uint32_t> candidates_;
  std::vector<std::int32_t> stack_;
  // Per target: the candidate slots and whether each is a neighbour (sized by gather_candidates).
  mutable std::vector<std::uint32_t> keep_;
  mutable std::vector<std::uint32_t> slots_;
};

}  // namespace tidesph::tree
