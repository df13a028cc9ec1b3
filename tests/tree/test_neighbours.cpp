#include <gtest/gtest.h>

#include <algorithm>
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

TEST(NeighbourFinder, FindsExactlyTheBruteForceNeighbours) {
  const Cloud c = cloud(2000, 2);
  const double q_max = 3.0;
  const Octree t(c.x, c.h, c.id, bounding_cube(c.x), 12);
  NeighbourFinder finder(t, q_max);
  std::vector<std::uint32_t> found(c.x.size());
  std::size_t total = 0;
  for (const Node& bucket : t.nodes()) {
    if (!bucket.leaf()) continue;
    Box box;
    double h_max = 0.0;
    for (std::uint32_t s = bucket.begin; s < bucket.end; ++s) {
      box.add(t.x[s], t.y[s], t.z[s]);
      h_max = std::max(h_max, t.h[s]);
    }
    const std::size_t bound = finder.gather_candidates(box, h_max);
    for (std::uint32_t s = bucket.begin; s < bucket.end; ++s) {
      const std::size_t n = finder.find(s, found.data());
      ASSERT_LE(n, bound);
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
  // A real search: neither empty nor everything.
  EXPECT_GT(total, 10 * c.x.size());
  EXPECT_LT(total, c.x.size() * c.x.size() / 4);
}

}  // namespace
}  // namespace tidesph::tree
