#pragma once
// Neighbour search in an octree: every point j with |x_i - x_j| < q_max max(h_i, h_j), by one
// walk per bucket of targets (tree::target_groups: a few tens of points), which copies the
// candidates' positions and h into contiguous arrays (in single precision about the bucket's
// centre where the CPU has AVX-512), then one vectorised filter per target.

#include <cstdint>
#include <vector>

#include "tidesph/tree/octree.hpp"

namespace tidesph::tree {

class NeighbourFinder {
 public:
  NeighbourFinder(const Octree& octree, double q_max) : octree_(octree), q_max_(q_max) {}

  // Collects the points of the leaves that may hold neighbours of any target inside `targets`
  // whose h is at most `h_targets`, in slot order. Returns their number: an upper bound on the
  // neighbours a target can have.
  std::size_t gather_candidates(const Box& targets, double h_targets);

  // How find() filters the candidates: the fastest the CPU offers (AVX-512's compress, where
  // present), or the portable vectorised loop. Both give the same neighbours.
  enum class Path { best, portable };
  // Room `out` needs beyond gather_candidates' bound: the AVX-512 path stores blocks of 16.
  static constexpr std::size_t out_spare = 16;

  // The neighbours of the point in `slot` (which gather_candidates must have covered), in
  // ascending slot order, the point itself included; returns their number. `out` must hold at
  // least the bound gather_candidates returned plus out_spare.
  std::size_t find(std::uint32_t slot, std::uint32_t* out, Path path = Path::best) const;

  // The candidates in single precision about the targets' centre, for the AVX-512 path's
  // pre-filter (neighbours.cpp), and their largest |coordinate| about it, targets' included.
  struct SingleCandidates {
    std::vector<float> x, y, z, h2;
    double centre[3] = {0.0, 0.0, 0.0};
    double extent = 0.0;
  };

 private:
  const Octree& octree_;
  double q_max_;
  std::vector<std::int32_t> stack_;
  std::vector<std::uint32_t> leaves_;
  std::size_t count_ = 0;
  // The bucket's candidates: slot, position, h^2 (padded to a multiple of 16 by points that are
  // no one's neighbour); and per target which of them are neighbours.
  // The doubles are filled when first needed (fill_doubles): the AVX-512 path seldom needs them.
  std::vector<std::uint32_t> slot_;
  mutable std::vector<double> x_, y_, z_, h2_;
  mutable bool doubles_ready_ = false;
  mutable std::vector<std::uint32_t> keep_;
  SingleCandidates single_;
  std::size_t find_portable(std::uint32_t slot, std::uint32_t* out) const;
  void fill_single(const Box& targets, std::size_t padded);
  void fill_doubles() const;
};

}  // namespace tidesph::tree
