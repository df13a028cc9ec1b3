#pragma once
// An octree over points in Morton (Z) order, shared by the SPH neighbour search and tree
// gravity. Pure: no MPI. Points are sorted by (Morton key in a given root cube, id), so when
// every rank uses the same cube the order of any subset of particles is the same on every rank
// count: sums over neighbours taken in slot order do not depend on the decomposition.

#include <cstdint>
#include <span>
#include <vector>

#include "tidesph/core/particles.hpp"

namespace tidesph::tree {

// The root cell: a cube with corner `lo` and side `size`.
struct Cube {
  Vec3 lo = Vec3::Zero();
  double size = 1.0;
};

// The smallest cube around [lo, hi], grown a little so that no point lies on its far faces.
Cube cube_around(const Vec3& lo, const Vec3& hi);
// The cube around the given points (a unit cube at the origin when there are none).
Cube bounding_cube(std::span<const Vec3> points);

// Axis-aligned box; empty (lo > hi) until a point is added.
struct Box {
  double lo[3] = {1e300, 1e300, 1e300};
  double hi[3] = {-1e300, -1e300, -1e300};
  void add(double x, double y, double z) {
    const double p[3] = {x, y, z};
    for (int d = 0; d < 3; ++d) {
      lo[d] = p[d] < lo[d] ? p[d] : lo[d];
      hi[d] = p[d] > hi[d] ? p[d] : hi[d];
    }
  }
  void add(const Box& b) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = b.lo[d] < lo[d] ? b.lo[d] : lo[d];
      hi[d] = b.hi[d] > hi[d] ? b.hi[d] : hi[d];
    }
  }
  bool empty() const { return lo[0] > hi[0]; }
};

// Squared distance between two boxes (0 when they overlap), and from a point to a box.
inline double distance_squared(const Box& a, const Box& b) {
  double d2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double below = a.lo[d] - b.hi[d], above = b.lo[d] - a.hi[d];
    const double gap = below > above ? below : above;
    d2 += gap > 0.0 ? gap * gap : 0.0;
  }
  return d2;
}
inline double distance_squared(const Box& a, const double (&p)[3]) {
  Box point;
  point.add(p[0], p[1], p[2]);
  return distance_squared(a, point);
}
// Squared distance from a point to the box's farthest corner.
inline double farthest_squared(const Box& a, const double (&p)[3]) {
  double d2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double to_lo = p[d] - a.lo[d], to_hi = a.hi[d] - p[d];
    const double far = to_lo > to_hi ? to_lo : to_hi;
    d2 += far * far;
  }
  return d2;
}

struct Node {
  std::uint32_t begin = 0;  // slots [begin, end)
  std::uint32_t end = 0;
  std::int32_t first_child = -1;  // children are first_child .. first_child + n_children - 1
  std::uint8_t n_children = 0;
  std::uint8_t level = 0;
  Box box;             // tight box of the node's points
  double h_max = 0.0;  // largest smoothing length of its points
  bool leaf() const { return first_child < 0; }
  std::uint32_t count() const { return end - begin; }
};

class Octree {
 public:
  Octree() = default;
  // A node is split while it holds more than `leaf_size` points and is above the finest level
  // (21 bits per axis); coincident points therefore share a leaf of any size.
  Octree(std::span<const Vec3> position, std::span<const double> smoothing_length,
         std::span<const ParticleId> id, const Cube& cube, std::uint32_t leaf_size);

  const std::vector<Node>& nodes() const { return nodes_; }
  // Input index of the point in each slot.
  const std::vector<std::uint32_t>& order() const { return order_; }
  std::size_t size() const { return order_.size(); }

  // Slot-ordered copies of the positions and smoothing lengths (structure of arrays, for the
  // vectorised loops), size() + 1 long once built: past the last slot a dummy far from every point
  // (coordinates far_dummy_coordinate, h 1), which the SPH passes pad their neighbour lists
  // with.
  static constexpr double far_dummy_coordinate = 1e150;  // r^2 ~ 3e300 stays finite
  std::vector<double> x, y, z, h;

 private:
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;
};

// A part of space that some points occupy: their box and largest smoothing length.
struct Region {
  Box box;
  double h_max = 0.0;
};
// The first nodes, depth first (so in slot order), holding at most `most_points` points each (or
// leaves): together they hold every point once. They average far fewer than most_points
// (target_groups below merges them for the walks).
std::vector<std::uint32_t> covering_nodes(const Octree& octree, std::uint32_t most_points);
// Their boxes: together they hold every point, more tightly than one box around all of them.
std::vector<Region> covering_regions(const Octree& octree, std::uint32_t most_points);

// A run of consecutive slots that walks treat as one group of targets.
struct SlotRange {
  std::uint32_t begin = 0, end = 0;
};
// Groups of targets for the walks ("buckets"), in slot order, holding every point once: the
// covering nodes of `most_points`, with siblings consecutive in slot (Morton) order merged
// while together they hold at most `most_points` (a leaf that holds more stays alone), so a
// group's box lies inside its parent's. An octree node of a few times most_points splits into
// octants of a few points each (a uniform ball's covering nodes of 32 hold 6 to 9 on average),
// and each walk's cost is shared by the targets of its group: merged, they hold ~3 times more.
std::vector<SlotRange> target_groups(const Octree& octree, std::uint32_t most_points);

// Morton key of a point in the cube: 21 bits per axis, interleaved (x lowest).
std::uint64_t morton_key(const Vec3& x, const Cube& cube);

}  // namespace tidesph::tree
