#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "../core/paths.hpp"
#include "tidesph/gravity/direct.hpp"
#include "tidesph/gravity/tree.hpp"

namespace tidesph::gravity {
namespace {

// A uniform sphere of radius 1 with h from its mean spacing (the seed's stars), a dense clump
// off centre, and a sparse halo: the tree's hard cases (off-centre mass, h varying by 10).
struct Cloud {
  std::vector<ParticleId> id;
  std::vector<Vec3> x;
  std::vector<double> m, h;
};

Cloud cloud(std::size_t n, unsigned seed) {
  Cloud c;
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (c.x.size() < n) {
    const Vec3 p(u(gen), u(gen), u(gen));
    if (p.squaredNorm() > 1.0) continue;
    const std::size_t k = c.x.size();
    if (k % 10 == 0) {
      c.x.push_back(Vec3(0.5, 0.2, 0) + 0.1 * p);  // clump
      c.h.push_back(0.02);
    } else if (k % 10 == 1) {
      c.x.push_back(3.0 * p);  // halo
      c.h.push_back(0.3);
    } else {
      c.x.push_back(p);
      c.h.push_back(1.0 / std::cbrt(static_cast<double>(n)));
    }
    c.m.push_back(1.0 / static_cast<double>(n));
  }
  c.id.resize(n);
  std::iota(c.id.begin(), c.id.end(), ParticleId{0});
  return c;
}

struct Errors {
  double p99 = 0, largest_over_rms = 0, potential_p99 = 0;
};

Errors compare(const std::vector<Vec3>& got, const std::vector<double>& got_phi,
               const std::vector<Vec3>& want, const std::vector<double>& want_phi) {
  std::vector<double> rel, rel_phi;
  double rms = 0, largest = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double da = (got[i] - want[i]).norm();
    rel.push_back(da / want[i].norm());
    rel_phi.push_back(std::abs(got_phi[i] - want_phi[i]) / std::abs(want_phi[i]));
    rms += want[i].squaredNorm();
    largest = std::max(largest, da);
  }
  rms = std::sqrt(rms / static_cast<double>(got.size()));
  const auto p99 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1))];
  };
  return {p99(rel), largest / rms, p99(rel_phi)};
}

void direct(const Cloud& c, std::span<const std::size_t> targets, std::vector<Vec3>& a,
            std::vector<double>& phi) {
  std::vector<ParticleId> tid;
  std::vector<Vec3> tx;
  for (std::size_t i : targets) {
    tid.push_back(c.id[i]);
    tx.push_back(c.x[i]);
  }
  a.assign(targets.size(), Vec3::Zero());
  phi.assign(targets.size(), 0.0);
  add_direct_gravity({c.id, c.x, c.m, c.h}, tid, tx, 1.0, a, phi);
}

struct TreeForces {
  std::vector<Vec3> a;
  std::vector<double> phi, work;
};

// The pull and potential on every particle of c by one tree of them all.
TreeForces tree_forces(const Cloud& c, const TreeSettings& settings) {
  const GravityTree tree(c.id, c.x, c.m, c.h, {}, {}, tree::bounding_cube(c.x), settings);
  TreeForces f{std::vector<Vec3>(c.x.size(), Vec3::Zero()), std::vector<double>(c.x.size()),
               std::vector<double>(c.x.size())};
  tree.add_forces(1.0, f.a, f.phi, f.work);
  return f;
}

TEST(TreeGravity, MatchesDirectSummationAtOpeningAngleHalf) {
  // The tree's accuracy target: at opening angle 0.5 the 99th percentile of |da|/|a| under 3e-3 and
  // the largest |da| under 3e-2 of the rms |a| (|a| vanishes at a sphere's centre).
  const Cloud c = cloud(6000, 3);
  std::vector<std::size_t> all(c.x.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::vector<Vec3> want;
  std::vector<double> want_phi;
  direct(c, all, want, want_phi);
  for (const double theta : {0.5, 0.3, 0.7}) {
    const TreeForces f = tree_forces(c, {.opening_angle = theta});
    const Errors e = compare(f.a, f.phi, want, want_phi);
    const double mean_work = std::accumulate(f.work.begin(), f.work.end(), 0.0) / 6000.0;
    std::printf(
        "theta %.1f: p99 |da|/|a| %.2e, max |da|/rms %.2e, p99 dphi/phi %.2e, "
        "%.0f interactions per particle\n",
        theta, e.p99, e.largest_over_rms, e.potential_p99, mean_work);
    if (theta == 0.5) {
      EXPECT_LT(e.p99, 3e-3);
      EXPECT_LT(e.largest_over_rms, 3e-2);
      EXPECT_LT(e.potential_p99, 3e-3);
    }
    // The tree is a real approximation: far fewer interactions than pairs.
    EXPECT_LT(mean_work, 0.5 * 6000);
  }
  // The softening clearance: how near a cell may act as a point (docs/scaling.md).
  for (const double clearance : {3.0, 4.5}) {
    const TreeForces f = tree_forces(c, {.opening_angle = 0.5, .softening_clearance = clearance});
    const Errors e = compare(f.a, f.phi, want, want_phi);
    std::printf(
        "clearance %.1f: p99 |da|/|a| %.2e, max |da|/rms %.2e, %.0f interactions per "
        "particle\n",
        clearance, e.p99, e.largest_over_rms,
        std::accumulate(f.work.begin(), f.work.end(), 0.0) / 6000.0);
    EXPECT_LT(e.p99, 3e-3);
  }
}

TEST(TreeGravity, HandVectorisedAndPortableKernelsAgree) {
  // Where the CPU has AVX-512, the per-target split of the near points into softened pairs and
  // point masses, and the point-mass and cell loops, are hand-vectorised; elsewhere portable
  // loops do them. Both round r^2 alike for the split and make the same one; the hand-written
  // loops take 1/r from vrsqrt14pd and two Newton steps (a few ulp from 1/sqrt(r^2)): measured
  // 8e-16 of the rms pull, 3.4e-16 of the largest |potential|. Asserted: 1e-13 of each, room
  // for rounding summed over ~2000 terms and for a point that sits on its clearance to the last
  // bit under another compiler (on a machine without AVX-512 both runs take the portable path,
  // and the test says so).
#if defined(__x86_64__) && defined(__GNUC__)
  if (!__builtin_cpu_supports("avx512f"))
    std::printf("no AVX-512 here: both runs take the portable kernels\n");
#endif
  Cloud c = cloud(3000, 7);
  for (std::size_t k = 2; k < 60; k += 10) c.x[k + 1] = c.x[k];  // coincident pairs
  // The compiled loops on each clone the CPU runs, against the default path.
  for (const bool symmetric : {false, true}) {
    const TreeForces fast =
        tree_forces(c, {.symmetric_softening = symmetric, .single_precision_far_field = false});
    testing::on_every_kernel_path([&](const testing::KernelPath& path) {
      if (!path.portable) return;
      const TreeForces portable =
          tree_forces(c, {.symmetric_softening = symmetric, .portable_kernels = true});
      // The hand-written walk takes the portable walk's decisions: the same interactions.
      EXPECT_EQ(fast.work, portable.work);
      double rms = 0.0, largest_da = 0.0, largest_phi = 0.0, largest_dphi = 0.0;
      for (std::size_t i = 0; i < c.x.size(); ++i) {
        rms += fast.a[i].squaredNorm();
        largest_da = std::max(largest_da, (fast.a[i] - portable.a[i]).norm());
        largest_phi = std::max(largest_phi, std::abs(fast.phi[i]));
        largest_dphi = std::max(largest_dphi, std::abs(fast.phi[i] - portable.phi[i]));
      }
      rms = std::sqrt(rms / static_cast<double>(c.x.size()));
      std::printf("%s, symmetric %d: largest |da| %.2e of the rms, |dphi| %.2e of the largest\n",
                  path.name().c_str(), symmetric, largest_da / rms, largest_dphi / largest_phi);
      EXPECT_LT(largest_da, 1e-13 * rms);
      EXPECT_LT(largest_dphi, 1e-13 * largest_phi);
    });
  }
}

TEST(TreeGravity, SinglePrecisionFarFieldKeepsToItsRounding) {
  // The hand-vectorised path takes a bucket's far cells and far point masses in single
  // precision, scaled about the bucket (tree_kernels.hpp, SingleFar): each term's relative rounding
  // is a few 2^-24 (6e-8). Summed over ~2000 terms of mixed sign in 16 float lanes, the pull's
  // error stays a small multiple of that times the sum of |terms|, which here is a few times
  // the rms pull. Asserted: 2e-6 of the rms and of the largest |potential|, still 500 times
  // below the tree's own error (p99 ~1e-3, MatchesDirectSummationAtOpeningAngleHalf). The
  // second cloud adds a far companion (10^5 away): its buckets' distances span more than single
  // precision is trusted with (r_max / r_min > 1e4), so they fall back to double, and give the
  // double loops' results to the bit.
#if defined(__x86_64__) && defined(__GNUC__)
  if (!__builtin_cpu_supports("avx512f"))
    std::printf("no AVX-512 here: both runs take the portable kernels\n");
#endif
  for (const bool companion : {false, true}) {
    Cloud c = cloud(3000, 11);
    if (companion)
      for (std::size_t k = 0; k < 200; ++k) c.x[k] = Vec3(1e5, 0, 0) + 1e-3 * c.x[k];
    for (const bool symmetric : {false, true}) {
      const TreeForces single = tree_forces(c, {.symmetric_softening = symmetric});
      const TreeForces twice =
          tree_forces(c, {.symmetric_softening = symmetric, .single_precision_far_field = false});
      // Measured on the sphere (the companion's own pulls are 10^6 times larger).
      const std::size_t first = companion ? 200 : 0;
      double rms = 0.0, largest_da = 0.0, largest_phi = 0.0, largest_dphi = 0.0;
      for (std::size_t i = 0; i < c.x.size(); ++i)
        ASSERT_TRUE(std::isfinite(single.a[i].squaredNorm() + single.phi[i])) << "particle " << i;
      for (std::size_t i = first; i < c.x.size(); ++i) {
        rms += twice.a[i].squaredNorm();
        largest_da = std::max(largest_da, (single.a[i] - twice.a[i]).norm());
        largest_phi = std::max(largest_phi, std::abs(twice.phi[i]));
        largest_dphi = std::max(largest_dphi, std::abs(single.phi[i] - twice.phi[i]));
      }
      rms = std::sqrt(rms / static_cast<double>(c.x.size() - first));
      std::printf(
          "companion %d symmetric %d: largest |da| %.2e of the rms, |dphi| %.2e of the "
          "largest\n",
          companion, symmetric, largest_da / rms, largest_dphi / largest_phi);
      EXPECT_LT(largest_da, 2e-6 * rms);
      EXPECT_LT(largest_dphi, 2e-6 * largest_phi);
      if (companion) {  // every bucket fell back: the double loops' own results
        EXPECT_EQ(largest_da, 0.0);
        EXPECT_EQ(largest_dphi, 0.0);
      }
#if defined(__x86_64__) && defined(__GNUC__)
      // ... and without the companion the single-precision loops ran (they differ by rounding).
      if (!companion && __builtin_cpu_supports("avx512f")) {
        EXPECT_GT(largest_da, 0.0);
      }
#endif
      // The same decisions either way: the interactions counted per target agree.
      EXPECT_EQ(single.work, twice.work);
    }
  }
}

TEST(TreeGravity, SymmetricSofteningAndCoincidentPointsMatchDirect) {
  // The conservative formulation's softening, h_ij = sqrt((h_i^2 + h_j^2) / 2), which the near
  // pairs, the far points' and the cells' clearance tests all read; and pairs of particles at
  // one place, whose potentials must leave out only the target itself (each other's
  // -G m 2 / (sqrt(pi) h_ij) term stays). Same bounds as the test above.
  Cloud c = cloud(6000, 5);
  for (std::size_t k = 2; k < 60; k += 10) c.x[k + 1] = c.x[k];  // six pairs in the sphere
  std::vector<ParticleId> tid = c.id;
  std::vector<Vec3> want(c.x.size(), Vec3::Zero());
  std::vector<double> want_phi(c.x.size(), 0.0);
  add_direct_gravity({c.id, c.x, c.m, c.h}, tid, c.x, 1.0, want, want_phi, c.h);
  const TreeForces f = tree_forces(c, {.opening_angle = 0.5, .symmetric_softening = true});
  const Errors e = compare(f.a, f.phi, want, want_phi);
  std::printf("symmetric softening: p99 |da|/|a| %.2e, max |da|/rms %.2e, p99 dphi/phi %.2e\n",
              e.p99, e.largest_over_rms, e.potential_p99);
  EXPECT_LT(e.p99, 3e-3);
  EXPECT_LT(e.largest_over_rms, 3e-2);
  EXPECT_LT(e.potential_p99, 3e-3);
  // The coincident pairs: the tree's potential is the direct sum's to the tree's accuracy
  // (without the partner's term it would be off by 2 m / (sqrt(pi) h |phi|), ~3e-3 here).
  for (std::size_t k = 2; k < 60; k += 10)
    for (const std::size_t i : {k, k + 1})
      EXPECT_NEAR(f.phi[i], want_phi[i], 1e-3 * std::abs(want_phi[i])) << "particle " << i;
}

TEST(TreeGravity, LocallyEssentialTreeFromAnotherPartMatchesDirect) {
  // Two "ranks" in one process: each part's targets get the other part's essentials (cells
  // acceptable for all of the target part's covering boxes, points elsewhere), and the forces
  // on part 0 then match direct summation over everything as closely as a single tree does.
  const Cloud c = cloud(6000, 4);
  Cloud part[2];
  std::vector<std::size_t> members[2];
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    const int side = c.x[i].x() + 0.3 * c.x[i].y() < 0.2 ? 0 : 1;
    members[side].push_back(i);
    part[side].id.push_back(c.id[i]);
    part[side].x.push_back(c.x[i]);
    part[side].m.push_back(c.m[i]);
    part[side].h.push_back(c.h[i]);
  }
  const tree::Cube cube = tree::bounding_cube(c.x);
  const GravityTree tree1(part[1].id, part[1].x, part[1].m, part[1].h, {}, {}, cube, {});
  const tree::Octree octree0(part[0].x, part[0].h, part[0].id, cube, 16);
  TargetRegion region;
  for (const tree::Region& r : tree::covering_regions(octree0, 200)) {
    region.boxes.push_back(r.box);
    region.extent.add(r.box);
  }
  std::vector<PointRecord> points;
  std::vector<MultipoleRecord> cells;
  tree1.export_essentials(region, points, cells);
  std::printf("part 1 sends %zu points and %zu cells for %zu boxes (of %zu particles)\n",
              points.size(), cells.size(), region.boxes.size(), part[1].x.size());
  // Fewer records than an allgather would send; how this shrinks with N is run/bench scaling's.
  EXPECT_LT(points.size() + cells.size(), part[1].x.size());
  EXPECT_GT(cells.size(), 10u);

  const GravityTree tree0(part[0].id, part[0].x, part[0].m, part[0].h, points, cells, cube, {});
  std::vector<Vec3> a(part[0].x.size(), Vec3::Zero()), want;
  std::vector<double> phi(part[0].x.size()), work(part[0].x.size()), want_phi;
  tree0.add_forces(1.0, a, phi, work);
  direct(c, members[0], want, want_phi);
  const Errors e = compare(a, phi, want, want_phi);
  std::printf("part 0 with essentials: p99 %.2e, max/rms %.2e, potential p99 %.2e\n", e.p99,
              e.largest_over_rms, e.potential_p99);
  EXPECT_LT(e.p99, 3e-3);
  EXPECT_LT(e.largest_over_rms, 3e-2);
  EXPECT_LT(e.potential_p99, 3e-3);
}

}  // namespace
}  // namespace tidesph::gravity
