#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>

#include "../core/paths.hpp"
#include "tidesph/gravity/direct.hpp"
#include "tidesph/gravity/softened_pair.hpp"

namespace tidesph::gravity {
namespace {

// A uniform ball with h from its spacing, a clump of small h, a halo of large h, and one pair
// of coincident particles: pairs from u = 0 through the series, the erf branch and the
// Newtonian chunks.
struct Cloud {
  std::vector<ParticleId> id;
  std::vector<Vec3> x;
  std::vector<double> m, h;
};

Cloud cloud(std::size_t n) {
  Cloud c;
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (c.x.size() < n) {
    const Vec3 p(u(gen), u(gen), u(gen));
    if (p.squaredNorm() > 1.0) continue;
    const std::size_t k = c.x.size();
    c.x.push_back(k % 7 == 0 ? Vec3(0.4, -0.3, 0.1) + 0.05 * p : k % 7 == 1 ? 4.0 * p : p);
    c.h.push_back(k % 7 == 0 ? 0.01 : k % 7 == 1 ? 0.5 : 0.08);
    c.m.push_back((1.0 + 0.5 * u(gen)) / static_cast<double>(n));
  }
  c.x[5] = c.x[4];  // coincident: no pull on each other, each other's potential at u = 0
  c.id.resize(n);
  std::iota(c.id.begin(), c.id.end(), ParticleId{100});
  return c;
}

// The pair functions of softened_pair.hpp summed one pair at a time in long double: the sum
// computed another way (scalar erf and exp, the Newtonian branch beyond u = 6.5, no chunks).
void pairwise(const Cloud& c, bool symmetric, std::vector<Vec3>& a, std::vector<double>& phi) {
  const std::size_t n = c.x.size();
  a.assign(n, Vec3::Zero());
  phi.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    long double sum[4] = {0, 0, 0, 0};
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double h = symmetric ? std::sqrt(0.5 * (c.h[i] * c.h[i] + c.h[j] * c.h[j])) : c.h[j];
      const Vec3 pull = softened_acceleration(c.x[i] - c.x[j], c.m[j], h, 1.0);
      for (int d = 0; d < 3; ++d) sum[d] += pull[d];
      sum[3] += softened_potential((c.x[i] - c.x[j]).norm(), c.m[j], h, 1.0);
    }
    a[i] =
        Vec3(static_cast<double>(sum[0]), static_cast<double>(sum[1]), static_cast<double>(sum[2]));
    phi[i] = static_cast<double>(sum[3]);
  }
}

TEST(DirectGravity, MatchesThePairFunctionsSummedOneByOne) {
  // 1500 particles: 6 chunks of 256 with a padded last one. The vectorised sum differs from the
  // pairwise one only by rounding: libmvec's erf and exp (4 ulp), 1/r^3 as (1/h)^3 (1/u)^3 (by
  // vrsqrt14pd and two Newton steps in the AVX-512 loops), and the order of ~1500 terms.
  // Measured: up to 1.3e-15 of the rms pull, either path; 1e-13 of it (and of |phi|) leaves a
  // factor 80, while a wrong branch, a lost chunk or a missing Newton step errs by > 1e-9.
  // Every path runs: where the CPU has AVX-512 the default is the hand-written one, and
  // portable_kernels forces the compiled loops, here on each clone the CPU runs.
  const Cloud c = cloud(1500);
  const double G = 0.7;
  testing::on_every_kernel_path([&](const testing::KernelPath& path) {
    const bool portable = path.portable;
    for (const bool symmetric : {false, true}) {
      std::vector<Vec3> want;
      std::vector<double> want_phi;
      pairwise(c, symmetric, want, want_phi);
      std::vector<Vec3> got(c.x.size(), Vec3::Zero());
      std::vector<double> got_phi(c.x.size(), 0.0);
      add_direct_gravity({c.id, c.x, c.m, c.h}, c.id, c.x, G, got, got_phi,
                         symmetric ? std::span<const double>(c.h) : std::span<const double>(),
                         portable);
      double rms = 0;
      for (const Vec3& w : want) rms += w.squaredNorm();
      rms = G * std::sqrt(rms / static_cast<double>(want.size()));
      double largest = 0.0, largest_phi = 0.0;
      for (std::size_t i = 0; i < c.x.size(); ++i) {
        largest = std::max(largest, (got[i] - G * want[i]).norm() / rms);
        largest_phi = std::max(largest_phi, std::abs(got_phi[i] / (G * want_phi[i]) - 1.0));
        EXPECT_LT((got[i] - G * want[i]).norm(), 1e-13 * rms)
            << "i = " << i << " sym " << symmetric << " " << path.name();
        EXPECT_NEAR(got_phi[i], G * want_phi[i], 1e-13 * std::abs(G * want_phi[i])) << "i = " << i;
      }
      std::printf("%s symmetric %d: largest |da| %.2e of the rms, |dphi / phi| %.2e\n",
                  path.name().c_str(), symmetric, largest, largest_phi);
    }
  });
}

TEST(DirectGravity, OneSourceAndNoneAgainstThePairFunction) {
  // A target that is not a source feels every source, itself included at its position: one
  // source at u = 1e-160 (the potential's limit 2 / (sqrt(pi) h), with u^2 below the normal
  // numbers, where an unguarded 1/u overflows), 0.05 (series), 2 (erf branch) and 20 (a
  // point-mass chunk); 1e-14 relative is a few ulp of the pair function. The tiniest offset
  // is taken from the origin, where it is not lost to rounding. With no sources nothing is
  // added.
  const double m = 0.3, h = 0.2, G = 1.7;
  const std::vector<ParticleId> id{7};
  const std::vector<double> mass{m}, smoothing{h};
  for (double u : {1e-160, 0.05, 2.0, 20.0}) {
    const std::vector<Vec3> source{u < 1e-100 ? Vec3::Zero() : Vec3(0.1, -0.2, 0.3)};
    const std::vector<ParticleId> target_id{8};
    const std::vector<Vec3> target{source[0] + Vec3(0.6, 0.0, 0.8) * (u * h)};
    std::vector<Vec3> a(1, Vec3(1.0, 2.0, 3.0));
    std::vector<double> phi(1, 0.0);
    add_direct_gravity({id, source, mass, smoothing}, target_id, target, G, a, phi);
    const Vec3 want = Vec3(1.0, 2.0, 3.0) + softened_acceleration(target[0] - source[0], m, h, G);
    // <=: at u = 1e-160 the pull (~1e-160) is lost in the 1, 2, 3 it is added to
    EXPECT_LE((a[0] - want).norm(), 1e-14 * (want - Vec3(1.0, 2.0, 3.0)).norm()) << "u = " << u;
    const double want_phi = softened_potential(u * h, m, h, G);
    EXPECT_NEAR(phi[0], want_phi, 1e-14 * std::abs(want_phi)) << "u = " << u;
    std::vector<Vec3> none(1, Vec3(1.0, 2.0, 3.0));
    std::vector<double> none_phi(1, 5.0);
    add_direct_gravity({{}, {}, {}, {}}, target_id, target, G, none, none_phi);
    EXPECT_EQ(none[0], Vec3(1.0, 2.0, 3.0));
    EXPECT_EQ(none_phi[0], 0.0);
  }
}

TEST(DirectGravity, AnySubsetOfTargetsGetsTheSameBits) {
  // A rank passes only its own targets, against every source: each target's sum must not
  // depend on which others are evaluated with it (Collision.OneAndTwoRanksAgree relies on it).
  const Cloud c = cloud(700);
  std::vector<Vec3> all(c.x.size(), Vec3::Zero());
  std::vector<double> all_phi(c.x.size(), 0.0);
  add_direct_gravity({c.id, c.x, c.m, c.h}, c.id, c.x, 1.0, all, all_phi);
  std::vector<ParticleId> odd_id;
  std::vector<Vec3> odd_x;
  for (std::size_t i = 1; i < c.x.size(); i += 2) {
    odd_id.push_back(c.id[i]);
    odd_x.push_back(c.x[i]);
  }
  std::vector<Vec3> odd(odd_id.size(), Vec3::Zero());
  std::vector<double> odd_phi(odd_id.size(), 0.0);
  add_direct_gravity({c.id, c.x, c.m, c.h}, odd_id, odd_x, 1.0, odd, odd_phi);
  for (std::size_t k = 0; k < odd.size(); ++k) {
    EXPECT_EQ(odd[k], all[2 * k + 1]);
    EXPECT_EQ(odd_phi[k], all_phi[2 * k + 1]);
  }
}

}  // namespace
}  // namespace tidesph::gravity
