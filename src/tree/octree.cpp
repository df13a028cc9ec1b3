#include "tidesph/tree/octree.hpp"

#include <algorithm>
#include <cmath>

#include "tidesph/core/threads.hpp"

namespace tidesph::tree {

namespace {

constexpr int bits_per_axis = 21;
constexpr double cells_per_axis = static_cast<double>(1u << bits_per_axis);

// Spreads the low 21 bits of v so that bit k lands on bit 3k.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

std::uint64_t cell_coordinate(double x, double lo, double scale) {
  const double c = std::floor((x - lo) * scale);
  if (!(c > 0.0)) return 0;  // also NaN (callers check positions first; this keeps keys valid)
  return c >= cells_per_axis ? (1u << bits_per_axis) - 1 : static_cast<std::uint64_t>(c);
}

struct SortEntry {
  std::uint64_t key;
  ParticleId id;
  std::uint32_t index;
};

bool by_key_then_id(const SortEntry& a, const SortEntry& b) {
  return a.key != b.key ? a.key < b.key : a.id < b.id;
}

// Sorts by (key, id), the order std::sort with by_key_then_id gives (ids are unique, so the
// order is total and the result unique), in O(n): stable least-significant-digit radix passes
// over the key, 11 bits each (a pass whose digit is one value for all is skipped), then each
// run of equal keys (points in one finest cell) by id. std::sort was 5 % of an Evrard run at
// 10^5, where every substep of the individual time steps builds the octrees anew.
void sort_entries(std::vector<SortEntry>& entries) {
  const std::size_t n = entries.size();
  if (n < 1024) {
    std::sort(entries.begin(), entries.end(), by_key_then_id);
    return;
  }
  constexpr int digit_bits = 11;
  constexpr std::size_t buckets = std::size_t{1} << digit_bits;
  constexpr int passes = (3 * bits_per_axis + digit_bits - 1) / digit_bits;
  std::vector<std::size_t> count(passes * buckets, 0);
  for (const SortEntry& e : entries)
    for (int p = 0; p < passes; ++p)
      ++count[p * buckets + ((e.key >> (p * digit_bits)) & (buckets - 1))];
  std::vector<SortEntry> buffer(n);
  for (int p = 0; p < passes; ++p) {
    std::size_t* start = count.data() + p * buckets;
    if (std::find(start, start + buckets, n) != start + buckets) continue;
    std::size_t at = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::size_t in_bucket = start[b];
      start[b] = at;
      at += in_bucket;
    }
    for (const SortEntry& e : entries)
      buffer[start[(e.key >> (p * digit_bits)) & (buckets - 1)]++] = e;
    entries.swap(buffer);
  }
  for (std::size_t first = 0; first < n;) {
    std::size_t last = first + 1;
    while (last < n && entries[last].key == entries[first].key) ++last;
    if (last - first > 1)
      std::sort(entries.begin() + static_cast<std::ptrdiff_t>(first),
                entries.begin() + static_cast<std::ptrdiff_t>(last), by_key_then_id);
    first = last;
  }
}

}  // namespace

Cube cube_around(const Vec3& lo, const Vec3& hi) {
  // Grown by 4e-9 of the side around the centre, so the far faces hold no point.
  const double side = (hi - lo).maxCoeff();
  Cube c;
  c.size = side > 0.0 ? side * (1.0 + 4e-9) : 1.0;
  c.lo = 0.5 * (lo + hi) - Vec3::Constant(0.5 * c.size);
  return c;
}

Cube bounding_cube(std::span<const Vec3> points) {
  if (points.empty()) return Cube{};
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return cube_around(lo, hi);
}

std::uint64_t morton_key(const Vec3& x, const Cube& cube) {
  const double scale = cells_per_axis / cube.size;
  return spread_bits(cell_coordinate(x[0], cube.lo[0], scale)) |
         spread_bits(cell_coordinate(x[1], cube.lo[1], scale)) << 1 |
         spread_bits(cell_coordinate(x[2], cube.lo[2], scale)) << 2;
}

Octree::Octree(std::span<const Vec3> position, std::span<const double> smoothing_length,
               std::span<const ParticleId> id, const Cube& cube, std::uint32_t leaf_size) {
  const std::size_t n = position.size();
  // The keys and the slot-ordered copies element by element, in blocks over the threads (each
  // element written once, whatever the thread: the same tree on any thread count).
  constexpr std::size_t block = 4096;
  const std::size_t blocks = (n + block - 1) / block;
  const auto no_state = [] { return 0; };
  std::vector<SortEntry> entries(n);
  core::parallel_for(blocks, no_state, [&](int, std::size_t b) {
    for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i)
      entries[i] = {morton_key(position[i], cube), id[i], static_cast<std::uint32_t>(i)};
  });
  sort_entries(entries);
  order_.resize(n);
  // One slot past the last: the far dummy (see octree.hpp).
  x.assign(n + 1, far_dummy_coordinate);
  y.assign(n + 1, far_dummy_coordinate);
  z.assign(n + 1, far_dummy_coordinate);
  h.assign(n + 1, 1.0);
  core::parallel_for(blocks, no_state, [&](int, std::size_t b) {
    for (std::size_t s = b * block; s < std::min(n, (b + 1) * block); ++s) {
      const std::uint32_t i = entries[s].index;
      order_[s] = i;
      x[s] = position[i][0];
      y[s] = position[i][1];
      z[s] = position[i][2];
      h[s] = smoothing_length[i];
    }
  });
  if (n == 0) return;

  nodes_.reserve(n / std::max<std::uint32_t>(leaf_size, 1) * 2 + 16);
  Node root;
  root.end = static_cast<std::uint32_t>(n);
  nodes_.push_back(root);
  // Split depth first; a node's children are allocated together, after it.
  std::vector<std::int32_t> to_split{0};
  while (!to_split.empty()) {
    const std::int32_t k = to_split.back();
    to_split.pop_back();
    const Node parent = nodes_[static_cast<std::size_t>(k)];
    if (parent.count() <= leaf_size || parent.level >= bits_per_axis) continue;
    const int shift = 3 * (bits_per_axis - 1 - parent.level);
    const auto first = static_cast<std::int32_t>(nodes_.size());
    std::uint32_t s = parent.begin;
    while (s < parent.end) {
      const std::uint64_t digit = (entries[s].key >> shift) & 7u;
      std::uint32_t e = s + 1;
      while (e < parent.end && ((entries[e].key >> shift) & 7u) == digit) ++e;
      Node child;
      child.begin = s;
      child.end = e;
      child.level = static_cast<std::uint8_t>(parent.level + 1);
      nodes_.push_back(child);
      s = e;
    }
    Node& p = nodes_[static_cast<std::size_t>(k)];
    p.first_child = first;
    p.n_children = static_cast<std::uint8_t>(nodes_.size() - static_cast<std::size_t>(first));
    // Children in reverse, so the first child is split (and numbered) first.
    for (std::int32_t c = static_cast<std::int32_t>(nodes_.size()) - 1; c >= first; --c)
      to_split.push_back(c);
  }

  // Tight boxes and largest h, children before parents (children have larger indices).
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    Node& node = nodes_[k];
    if (node.leaf()) {
      for (std::uint32_t s = node.begin; s < node.end; ++s) {
        node.box.add(x[s], y[s], z[s]);
        node.h_max = std::max(node.h_max, h[s]);
      }
    } else {
      for (int c = 0; c < node.n_children; ++c) {
        const Node& child = nodes_[static_cast<std::size_t>(node.first_child + c)];
        node.box.add(child.box);
        node.h_max = std::max(node.h_max, child.h_max);
      }
    }
  }
}

std::vector<std::uint32_t> covering_nodes(const Octree& octree, std::uint32_t most_points) {
  std::vector<std::uint32_t> covering;
  const auto& nodes = octree.nodes();
  if (nodes.empty()) return covering;
  std::vector<std::int32_t> stack{0};
  while (!stack.empty()) {
    const auto k = stack.back();
    stack.pop_back();
    const Node& node = nodes[static_cast<std::size_t>(k)];
    if (node.leaf() || node.count() <= most_points) {
      covering.push_back(static_cast<std::uint32_t>(k));
      continue;
    }
    for (int c = node.n_children - 1; c >= 0; --c) stack.push_back(node.first_child + c);
  }
  return covering;
}

namespace {

void add_target_groups(const std::vector<Node>& nodes, std::size_t k, std::uint32_t most_points,
                       std::vector<SlotRange>& groups) {
  const Node& node = nodes[k];
  if (node.leaf() || node.count() <= most_points) {
    groups.push_back({node.begin, node.end});
    return;
  }
  // Children in slot order: runs of small ones merged, large ones walked into where they lie,
  // so the groups stay in slot order.
  SlotRange run{node.begin, node.begin};
  for (int c = 0; c < node.n_children; ++c) {
    const auto child_index = static_cast<std::size_t>(node.first_child + c);
    const Node& child = nodes[child_index];
    const bool fits = child.count() <= most_points || child.leaf();
    if (!fits || run.end - run.begin + child.count() > most_points) {
      if (run.end > run.begin) groups.push_back(run);
      run = {child.begin, child.begin};
    }
    if (fits) {
      run.end = child.end;
    } else {
      add_target_groups(nodes, child_index, most_points, groups);
      run = {child.end, child.end};
    }
  }
  if (run.end > run.begin) groups.push_back(run);
}

}  // namespace

std::vector<SlotRange> target_groups(const Octree& octree, std::uint32_t most_points) {
  std::vector<SlotRange> groups;
  if (!octree.nodes().empty()) add_target_groups(octree.nodes(), 0, most_points, groups);
  return groups;
}

std::vector<Region> covering_regions(const Octree& octree, std::uint32_t most_points) {
  std::vector<Region> regions;
  for (std::uint32_t k : covering_nodes(octree, most_points))
    regions.push_back({octree.nodes()[k].box, octree.nodes()[k].h_max});
  return regions;
}

}  // namespace tidesph::tree
