#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>

#include "tidesph/tree/neighbours.hpp"
#include "tidesph/tree/octree.hpp"

namespace tidesph::tree {
namespace {

// A dense clump inside a sparse halo, h varying by a factor 20, and a few coincident points:
// the shapes a collapse or a disruption produces.
struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> h;
  std::vector<ParticleId> id;
};

Cloud cloud(std::size_t n, unsigned seed) {
  Cloud c;
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double scale = i % 3 == 0 ? 0.05 : 1.0;
    c.x.emplace_back(scale * normal(gen), scale * normal(gen), scale * normal(gen));
    c.h.push_back(scale * (0.05 + 0.2 * uniform(gen)));
  }
  for (std::size_t k = 0; k < 5; ++k) c.x[n - 1 - k] = c.x[0];  // six points at one place
  c.id.resize(n);
  std::iota(c.id.begin(), c.id.end(), ParticleId{0});
  std::shuffle(c.id.begin(), c.id.end(), gen);  // ids unrelated to position
  return c;
}

TEST(Octree, SlotsFollowMortonOrderAndNodesTheirPoints) {
  const Cloud c = cloud(3000, 1);
  const Cube cube = bounding_cube(c.x);
  const Octree t(c.x, c.h, c.id, cube, 8);
  ASSERT_EQ(t.size(), c.x.size());
  std::vector<bool> seen(c.x.size(), false);
  for (std::size_t s = 0; s < t.size(); ++s) {
    const std::uint32_t i = t.order()[s];
    EXPECT_FALSE(seen[i]);
    seen[i] = true;
    EXPECT_EQ(t.x[s], c.x[i][0]);
    EXPECT_EQ(t.h[s], c.h[i]);
    if (s > 0) {
      const std::uint32_t p = t.order()[s - 1];
      const auto kp = morton_key(c.x[p], cube), ki = morton_key(c.x[i], cube);
      EXPECT_TRUE(kp < ki || (kp == ki && c.id[p] < c.id[i])) << "slot " << s;
    }
  }
  std::size_t in_leaves = 0;
  for (const Node& node : t.nodes()) {
    const double eps = 0.0;
    double h_max = 0.0;
    for (std::uint32_t s = node.begin; s < node.end; ++s) {
      const double p[3] = {t.x[s], t.y[s], t.z[s]};
      EXPECT_EQ(distance_squared(node.box, p), eps);
      h_max = std::max(h_max, t.h[s]);
    }
    EXPECT_EQ(node.h_max, h_max);
    if (node.leaf()) {
      in_leaves += node.count();
      // Only a leaf at the finest level (coincident points) may exceed the leaf size.
      EXPECT_TRUE(node.count() <= 8 || node.level == 21) << node.count();
    } else {
      EXPECT_EQ(t.nodes()[static_cast<std::size_t>(node.first_child)].begin, node.begin);
      EXPECT_EQ(t.nodes()[static_cast<std::size_t>(node.first_child + node.n_children - 1)].end,
                node.end);
    }
  }
  EXPECT_EQ(in_leaves, c.x.size());
}

TEST(Octree, SortsTightClustersInMortonOrder) {
  // 2000 points (the radix path: 1024 or more) inside 1e-4 of the cube's side near one corner:
  // the high digits of every key are one value, so the radix sort skips those passes; a
  // third of the points sit on a coarse grid of 1e-6, so many keys are equal (one finest
  // cell of 2^-21 holds several) and their order is by id.
  Cloud c = cloud(2000, 4);
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    c.x[i] = Vec3(0.1, 0.1, 0.1) + 1e-5 * c.x[i];
    if (i % 3 == 0) c.x[i] = (c.x[i] * 1e6).array().round().matrix() * 1e-6;
  }
  // The cube reaches (1, 1, 1): the cluster fills a 10^-4 corner of it.
  const std::vector<Vec3> corners = {Vec3(0.099, 0.099, 0.099), Vec3(1.0, 1.0, 1.0)};
  const Cube cube = bounding_cube(corners);
  const Octree t(c.x, c.h, c.id, cube, 8);
  std::size_t ties = 0;
  for (std::size_t s = 1; s < t.size(); ++s) {
    const std::uint32_t p = t.order()[s - 1], i = t.order()[s];
    const auto kp = morton_key(c.x[p], cube), ki = morton_key(c.x[i], cube);
    ASSERT_TRUE(kp < ki || (kp == ki && c.id[p] < c.id[i])) << "slot " << s;
    ties += kp == ki ? 1 : 0;
  }
  std::vector<std::uint32_t> sorted(t.order().begin(), t.order().end());
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k);
  EXPECT_GT(ties, 10u);  // the tie pass was needed
}

// Every leaf's targets' neighbours, by the finder's fastest filter and its portable loop,
// against brute force; `total` counts the neighbours found in all. (void: gtest's ASSERTs.)
void check_against_brute_force(const Cloud& c, double q_max, std::size_t& total) {
  const Octree t(c.x, c.h, c.id, bounding_cube(c.x), 12);
  NeighbourFinder finder(t, q_max);
  std::vector<std::uint32_t> found, portable;
  total = 0;
  for (const Node& bucket : t.nodes()) {
    if (!bucket.leaf()) continue;
    Box box;
    double h_max = 0.0;
    for (std::uint32_t s = bucket.begin; s < bucket.end; ++s) {
      box.add(t.x[s], t.y[s], t.z[s]);
      h_max = std::max(h_max, t.h[s]);
    }
    const std::size_t bound = finder.gather_candidates(box, h_max);
    // Exactly the room the contract asks for, so that a sanitizer build catches an overrun.
    found.assign(bound + NeighbourFinder::out_spare, 0);
    portable.assign(found.size(), 0);
    found.shrink_to_fit();
    portable.shrink_to_fit();
    for (std::uint32_t s = bucket.begin; s < bucket.end; ++s) {
      const std::size_t n = finder.find(s, found.data());
      ASSERT_LE(n, bound);
      // The CPU's fastest filter (AVX-512 where present) and the portable loop agree.
      ASSERT_EQ(finder.find(s, portable.data(), NeighbourFinder::Path::portable), n);
      ASSERT_TRUE(std::equal(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(n),
                             portable.begin()));
      EXPECT_TRUE(std::is_sorted(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(n)));
      std::set<std::uint32_t> mine;
      for (std::size_t k = 0; k < n; ++k) mine.insert(t.order()[found[k]]);
      const std::uint32_t i = t.order()[s];
      std::set<std::uint32_t> brute;
      for (std::uint32_t j = 0; j < c.x.size(); ++j)
        if ((c.x[i] - c.x[j]).squaredNorm() < q_max * q_max * std::pow(std::max(c.h[i], c.h[j]), 2))
          brute.insert(j);
      ASSERT_EQ(mine, brute) << "target " << i;
      total += n;
    }
  }
#if defined(__x86_64__) && defined(__GNUC__)
  if (!__builtin_cpu_supports("avx512f"))
    std::printf("no AVX-512 here: both filters were the portable loop\n");
#endif
}

TEST(NeighbourFinder, FindsExactlyTheBruteForceNeighbours) {
  Cloud c = cloud(2000, 2);
  // Two targets whose h is far below their bucket's extent: the AVX-512 path's pre-filter
  // margin would pass 1e-3, so it takes the double filter alone (filling the double copies).
  c.h[7] = 1e-6;
  c.h[8] = 3e-6;
  std::size_t total = 0;
  check_against_brute_force(c, 3.0, total);
  // A real search: neither empty nor everything.
  EXPECT_GT(total, 10 * c.x.size());
  EXPECT_LT(total, c.x.size() * c.x.size() / 4);
}

TEST(NeighbourFinder, PairsExactlyOnTheCutAreLeftOutByEveryFilter) {
  // A lattice of spacing 1/4 with q_max = 2, h = 1/4 at every other point and 1/4 (1 + 2^-30)
  // at the others: every coordinate, offset and r^2 is exact in binary, and the pairs two
  // spacings apart lie on the cut itself (r^2 = q_max^2 h^2 = 1/4: not neighbours) or 2e-9
  // inside it (neighbours, where either h is the larger). The AVX-512 path's single-precision
  // pre-filter cannot decide them (they lie within its margin), so nearly every block of 16
  // candidates takes its exact double test, through the slots, with the padding lanes of the
  // last block masked off: a pair kept or dropped wrongly there, or a padding slot kept, shows
  // against brute force.
  Cloud c;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) {
        c.x.emplace_back(0.25 * (i - 2.5), 0.25 * (j - 2.5), 0.25 * (k - 2.5));  // about 0
        // h alternates every two spacings, so the pairs on the cut join unequal h.
        c.h.push_back((i / 2 + j / 2 + k / 2) % 2 == 0 ? 0.25 : 0.25 * (1.0 + 0x1p-30));
      }
  c.id.resize(c.x.size());
  std::iota(c.id.begin(), c.id.end(), ParticleId{0});
  std::size_t total = 0;
  check_against_brute_force(c, 2.0, total);
  // Inside the cut: the 6 axis, 12 face-diagonal and 8 body-diagonal neighbours and the point
  // itself, fewer at the lattice's faces.
  EXPECT_GT(total, 10 * c.x.size());
  EXPECT_LT(total, 27 * c.x.size());
}

// Checks target_groups(t, most): the groups cover every slot once, in slot order; each is a
// run of whole covering nodes of one parent (or one node), at most `most` points unless it is a
// single leaf that holds more; and the merge is greedy: two neighbouring groups of one parent
// could not have been one. Returns the mean points per group.
double check_target_groups(const Octree& t, std::uint32_t most) {
  const auto& nodes = t.nodes();
  std::vector<std::int32_t> parent(nodes.size(), -1);
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < nodes[k].n_children; ++c)
      parent[static_cast<std::size_t>(nodes[k].first_child + c)] = static_cast<std::int32_t>(k);
  const std::vector<std::uint32_t> covering = covering_nodes(t, most);
  const std::vector<SlotRange> groups = target_groups(t, most);
  std::uint32_t next = 0;
  std::size_t node = 0;  // covering nodes are in slot order too
  std::vector<std::int32_t> group_parent;
  for (const SlotRange& g : groups) {
    EXPECT_EQ(g.begin, next);
    EXPECT_GT(g.end, g.begin);
    // Whole covering nodes, all children of one parent.
    std::set<std::int32_t> parents;
    std::uint32_t at = g.begin;
    while (node < covering.size() && nodes[covering[node]].begin < g.end) {
      const Node& n = nodes[covering[node]];
      EXPECT_EQ(n.begin, at) << "a covering node split between groups";
      at = n.end;
      parents.insert(parent[covering[node]]);
      ++node;
    }
    EXPECT_EQ(at, g.end);
    EXPECT_EQ(parents.size(), 1u);
    group_parent.push_back(*parents.begin());
    if (g.end - g.begin > most) {
      bool one_leaf = false;
      for (const Node& n : nodes) one_leaf |= n.leaf() && n.begin == g.begin && n.end == g.end;
      EXPECT_TRUE(one_leaf) << "a group of " << g.end - g.begin << " > " << most;
    }
    next = g.end;
  }
  EXPECT_EQ(next, t.size());
  EXPECT_EQ(node, covering.size());
  for (std::size_t k = 1; k < groups.size(); ++k) {
    if (group_parent[k] == group_parent[k - 1] && groups[k - 1].end == groups[k].begin) {
      EXPECT_GT(groups[k].end - groups[k - 1].begin, most) << "groups " << k - 1 << " and " << k;
    }
  }
  return static_cast<double>(t.size()) / static_cast<double>(groups.size());
}

// A uniform ball's covering nodes of 32 hold ~6 points on average (6.2 measured at 10^5): an
// octree node of a few times 32 splits into octants of a few each. Its groups hold over 20.
TEST(Octree, TargetGroupsCoverEverySlotOnceAndAreFull) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Cloud ball;
  while (ball.x.size() < 20000) {
    const Vec3 p(uniform(gen), uniform(gen), uniform(gen));
    if (p.squaredNorm() < 1.0) ball.x.push_back(p);
  }
  ball.h.assign(ball.x.size(), 0.05);
  ball.id.resize(ball.x.size());
  std::iota(ball.id.begin(), ball.id.end(), ParticleId{0});
  const Octree t(ball.x, ball.h, ball.id, bounding_cube(ball.x), 16);
  for (const std::uint32_t most : {8u, 32u, 100u}) check_target_groups(t, most);
  const double mean_group = check_target_groups(t, 32);
  const double mean_node =
      static_cast<double>(t.size()) / static_cast<double>(covering_nodes(t, 32).size());
  std::printf("points per bucket: covering nodes %.1f, groups %.1f\n", mean_node, mean_group);
  EXPECT_LT(mean_node, 10.0);
  EXPECT_GT(mean_group, 20.0);

  // The clustered cloud, with 40 more points at one place: a leaf at the tree's depth limit
  // that holds more than any group may, which stays a group of its own.
  Cloud c = cloud(5000, 3);
  for (std::size_t k = 0; k < 40; ++k) c.x[100 + k] = c.x[1];
  const Octree clustered(c.x, c.h, c.id, bounding_cube(c.x), 8);
  check_target_groups(clustered, 32);
  std::uint32_t largest = 0;
  for (const SlotRange& g : target_groups(clustered, 32))
    largest = std::max(largest, g.end - g.begin);
  EXPECT_GE(largest, 41u);
}

}  // namespace
}  // namespace tidesph::tree
