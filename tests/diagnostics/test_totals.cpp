#include <gtest/gtest.h>

#include "tidesph/diagnostics/totals.hpp"

namespace tidesph::diagnostics {
namespace {

TEST(RadiusEnclosing, IsTheExactOrderStatisticOnAnyRankCount) {
  const domain::Communicator world = domain::Communicator::world();
  // 1000 points at radii 0.001 k, k = 1..1000, in assorted directions: ceil(0.8 * 1000) = 800
  // of them lie within 0.8, and the answer is that radius exactly (as sqrt(r^2) rounds).
  std::vector<Vec3> mine;
  for (int k = 1; k <= 1000; ++k) {
    if (k % world.size() != world.rank()) continue;
    const double r = 0.001 * k;
    const Vec3 direction = Vec3(std::sin(k), std::cos(3.0 * k), 0.5).normalized();
    mine.push_back(Vec3(2, 0, 0) + r * direction);
  }
  const double r80 = radius_enclosing(world, mine, Vec3(2, 0, 0), 0.8);
  EXPECT_NEAR(r80, 0.8, 1e-15);
  EXPECT_EQ(radius_enclosing(world, mine, Vec3(2, 0, 0), 1.0),
            radius_enclosing(world, mine, Vec3(2, 0, 0), 0.9995));
}

TEST(Totals, SumsOverRanks) {
  const domain::Communicator world = domain::Communicator::world();
  Particles p;
  // Rank r owns one particle of mass r+1 moving at speed 2 along x.
  p.add_local(static_cast<ParticleId>(world.rank()), Vec3(world.rank(), 0, 0), Vec3(2, 0, 0),
              world.rank() + 1.0, 1.0, 1.0);
  const std::vector<double> u{0.5}, phi{-1.0};
  const Totals t = measure_totals(world, p, u, phi);
  const double mass = world.size() * (world.size() + 1) / 2.0;
  EXPECT_EQ(t.n_gas, static_cast<std::uint64_t>(world.size()));
  EXPECT_DOUBLE_EQ(t.mass_gas, mass);
  EXPECT_DOUBLE_EQ(t.e_kin, 2.0 * mass);
  EXPECT_DOUBLE_EQ(t.e_int, 0.5 * mass);
  EXPECT_DOUBLE_EQ(t.e_grav, -0.5 * mass);
  EXPECT_DOUBLE_EQ(t.momentum.x(), 2.0 * mass);
}

TEST(Totals, AngularMomentumCarriesThePotentialsFactor) {
  // Rank r owns a particle of mass 1 at (r + 1, 0, 0) moving at (0, 3, 0): m (x v_y - y v_x) =
  // 3 (r + 1). With the generalized Newtonian factor k_i (here 1 + 0.1 (r + 1)) lz is
  // sum m k (x v_y - y v_x); the external energy is summed as given.
  const domain::Communicator world = domain::Communicator::world();
  Particles p;
  const double x = world.rank() + 1.0;
  p.add_local(static_cast<ParticleId>(world.rank()), Vec3(x, 0, 0), Vec3(0, 3, 0), 1.0, 1.0, 1.0);
  const std::vector<double> none, external{-2.0}, factor{1.0 + 0.1 * x};
  const Totals plain = measure_totals(world, p, none, none, external);
  const Totals weighted = measure_totals(world, p, none, none, external, factor);
  double lz = 0.0, lz_weighted = 0.0;
  for (int r = 1; r <= world.size(); ++r) {
    lz += 3.0 * r;
    lz_weighted += 3.0 * r * (1.0 + 0.1 * r);
  }
  EXPECT_DOUBLE_EQ(plain.lz, lz);
  EXPECT_DOUBLE_EQ(weighted.lz, lz_weighted);
  EXPECT_DOUBLE_EQ(weighted.e_ext, -2.0 * world.size());
}

}  // namespace
}  // namespace tidesph::diagnostics
